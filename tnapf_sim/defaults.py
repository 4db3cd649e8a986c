"""Defaults that several layers share, written once: the Kobuki's geometry (its
kobuki_description URDF, as robots/kobuki.urdf) and the paper's 0.1 m planning cells."""

#: Radius of the Kobuki base's collision cylinder (m): the robot, the collision monitor, figures.
KOBUKI_RADIUS = 0.176
#: Obstacles grow by this for planning (m): the Kobuki's radius plus a 7.4 cm margin; the cost
#: grid's inscribed radius.
INFLATION_RADIUS = 0.25
#: Planning grid cell (m), as in the paper's Figures 10 and 16.
PLANNING_RESOLUTION = 0.1
