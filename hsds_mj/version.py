"""The package version (one home: hsds_mj.__version__, the manifest, the calibration header)."""
__version__ = "0.1.0"
