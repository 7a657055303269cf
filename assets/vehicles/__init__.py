"""Vehicle and ship descriptions: URDF geometry plus a YAML of physical parameters."""
