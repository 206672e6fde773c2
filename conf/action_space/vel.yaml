# Velocity reference (3-D) through a P loop into the acceleration chain.
name: vel
scales: {vel_scale_m_s: 2.0}
