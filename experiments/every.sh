# Sourced by the recipes that snapshot their work into the device's output folder while a
# command runs:
#   every SECONDS STOP_FILE COMMAND...   run COMMAND every SECONDS s until STOP_FILE exists
#                                        (start it in the background; touch STOP_FILE, then wait)
every() {
  local period=$1 stop=$2 next=$((SECONDS + $1))
  shift 2
  while [ ! -e "$stop" ]; do
    sleep 2
    if [ "$SECONDS" -ge "$next" ]; then "$@"; next=$((SECONDS + period)); fi
  done
}
