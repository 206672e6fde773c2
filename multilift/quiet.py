"""Imported first by the command-line entry points: `multilift.console.quiet_third_party()`.

An import, not a call, because the noise it removes is printed while later imports load
(mujoco.mjx's warp probe); importing anything else of multilift stays free of side effects.
"""

from multilift.console import quiet_third_party

quiet_third_party()
