"""Bundled scenario files (TOML), found with importlib.resources."""
