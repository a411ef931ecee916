"""CasADi backend of legdyn: ``from generated.casadi import <model>``."""
