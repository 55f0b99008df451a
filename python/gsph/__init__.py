"""GSPH: scenes, runners and analysis for the Galerkin SPH LAMMPS package."""

__version__ = "0.1.0"
