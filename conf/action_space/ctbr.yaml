# Collective thrust + body rates (4-D) straight into INDI; no disturbance compensation.
name: ctbr
scales: {rate_scale_rad_s: 3.0}
