name: hover
duration_s: 10.0
reference: hover
fixed_start: true
