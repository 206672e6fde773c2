# python -m multilift.eval run=<run or policy folder> scenario=<name> eval=<preset> repetitions=R seed=S
defaults:
  - eval: clean
  - scenario: random_goals
  - _self_

run: ???
repetitions: 10
seed: 0
out: null            # default: <run>/eval/<scenario>
mcap: true
video: true          # rep0.mp4 of repetition 0 (skipped, with a message, where no OpenGL backend exists)
video_width: 320
video_height: 240
video_fps: 30
