# Acceleration only (3-D); body rates from the tilt loop.
name: acc
scales: {acc_scale_m_s2: 5.0}
