"""Aerodynamic models: DeLaurier/Kim modified strip theory (mst), strips and the tail."""
