# Sourced by the recipes: refuse a bad environment setting before anything starts,
# naming the variable and what it allows.
#   require_int NAME...    positive integers
#   require_bool NAME...   true or false
#   require_among LABEL WORDS ALLOWED...   every word of WORDS (one argument) is in ALLOWED
require_int() {
  local name
  for name in "$@"; do
    if ! [[ "${!name}" =~ ^[1-9][0-9]*$ ]]; then
      echo "$name=${!name} must be a positive integer" >&2; exit 2
    fi
  done
}
require_bool() {
  local name
  for name in "$@"; do
    if [ "${!name}" != true ] && [ "${!name}" != false ]; then
      echo "$name=${!name} must be true or false" >&2; exit 2
    fi
  done
}
require_among() {
  local label=$1 words=$2 word
  shift 2
  for word in $words; do
    if [[ " $* " != *" $word "* ]]; then
      echo "$label: '$word' is not one of: $*" >&2; exit 2
    fi
  done
}
