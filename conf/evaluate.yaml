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
