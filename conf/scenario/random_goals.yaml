# Goals from the training distribution; spawn random too.
name: random_goals
duration_s: 20.0
reference: null
fixed_start: false
