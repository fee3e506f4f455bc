"""URDF models shipped with safeadmit_drake, the package ``safeadmit_drake`` of ``package://`` URLs."""

import pathlib

MODELS_FOLDER = pathlib.Path(__file__).parent
"""The folder of the shipped models."""
