"""URDF models shipped with safeadmit_drake (see ``safeadmit_drake.arm``)."""
