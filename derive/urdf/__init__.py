"""Robots from URDF files: the parser (``parse``), its data (``tree``), synthetic URDFs."""
