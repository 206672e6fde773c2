# Acceleration + roll/pitch body-rate feed-forward (5-D), disturbance-compensating chain.
name: accbr
scales: {acc_scale_m_s2: 5.0, rate_scale_rad_s: 3.0}
