# Setpoint with the load 15.4 % heavier than trained (+0.216 kg). The paper's freely moving items
# are not modelled yet: the extra mass is rigid.
name: load_mismatch
duration_s: 20.0
reference: setpoint
fixed_start: true
load_mass_scale: 1.154
