"""Shipped wing designs (TOML). Installed as the package data ``orni_exudyn.fem_models``."""
