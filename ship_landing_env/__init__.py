"""ship-landing-env: land a tilt-rotor UAV on a moving ship deck inside its rest period.

Importing this package registers the Gymnasium environments.
"""

from __future__ import annotations

__version__ = "0.1.0"
