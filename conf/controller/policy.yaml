# The saved policy of `run=` (default).
name: policy
