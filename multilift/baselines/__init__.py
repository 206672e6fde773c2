"""Model-based baselines scored by the same harness as the policies (`controller=<name>`)."""
