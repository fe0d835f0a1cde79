"""2D LBM-DEM simulator of immersed granular flows (Amarsid et al., PRE 96, 012901, 2017)."""

__version__ = "0.11.1"
