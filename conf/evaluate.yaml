# python -m multilift.eval run=<run or policy folder> scenario=<name> eval=<preset> repetitions=R seed=S
# controller=geometric: the centralized baseline on the same plant (run= optional, the task only)
defaults:
  - controller: policy
  - eval: clean
  - scenario: random_goals
  - _self_

run: ???             # required for controller=policy
repetitions: 10
seed: 0
out: null            # default: <run>/eval/<preset>/<scenario> (a baseline: runs/<controller>/<preset>/<scenario>)
mcap: true
video: true          # rep0.mp4 of repetition 0 (skipped, with a message, where no OpenGL backend exists)
video_width: 320
video_height: 240
video_fps: 30
