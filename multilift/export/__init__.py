"""Deployable policies: the saved actor folder read and run with NumPy alone."""
