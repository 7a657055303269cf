"""PyBullet simulation of the tilt-rotor over the moving deck: vehicle effects,
inner controller, ship kinematics and the world."""
