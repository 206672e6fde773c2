"""Physical constants of the flycrane plant (docs/plant.md; "(code)" = the authors' public code).

Every number carries its unit in the name. Nothing else in the package hard-codes a plant value:
team configs and controller parameters default to these.
"""

GRAVITY_M_S2 = 9.81

# MAV (quadrotor, X configuration).
MAV_MASS_KG = 0.6
MAV_INERTIA_KG_M2 = (0.00164, 0.00184, 0.0030)
ROTOR_ARM_M = 0.106
ROTOR_TORQUE_COEFF_M = 0.022  # yaw drag torque per newton of thrust (kappa)
ROTOR_THRUST_COEFF_N_S2 = 1.5625e-6  # thrust = k * w^2, w in rad/s
ROTOR_TAU_S = 0.033  # first-order rotor-speed time constant
ROTOR_SPEED_MIN_RAD_S = 150.0
ROTOR_SPEED_MAX_RAD_S = 2800.0
ROTOR_THRUST_MAX_N = 6.25  # per rotor; saturates the quadratic map

# Load ("basket").
LOAD_MASS_KG = 1.4
LOAD_INERTIA_KG_M2 = (0.02625, 0.03792, 0.05892)
LOAD_HALF_SIZE_M = (0.3, 0.25, 0.06)  # box whose top face carries the attachment points

# Cables.
CABLE_LENGTH_M = 1.0
CABLE_MASS_KG = 0.0236
CABLE_RADIUS_M = 0.005

# Rates.
PHYSICS_DT_S = 1.0 / 300.0
SUBSTEPS_PER_POLICY_STEP = 3  # policy at 100 Hz
POLICY_DT_S = PHYSICS_DT_S * SUBSTEPS_PER_POLICY_STEP
EPISODE_DURATION_S = 20.0

# Low-level filters (12 Hz first-order low-pass at 300 Hz, code).
FILTER_CUTOFF_HZ = 12.0

# Hardware reference (model-mismatch tests, code).
HW_LOAD_MASS_KG = 1.45
HW_LOAD_INERTIA_KG_M2 = (0.04, 0.05, 0.08)
HW_ATTACHMENTS_M = ((0.26, 0.22, 0.06), (0.26, -0.22, 0.06), (-0.28, 0.0, 0.06))
