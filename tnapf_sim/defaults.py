"""Defaults that several layers share, written once: the Kobuki's geometry (its
kobuki_description URDF, as robots/kobuki.urdf) and the paper's 0.1 m planning cells."""

#: Radius of the Kobuki base's collision cylinder (m): the robot's footprint (Nav2's
#: robot_radius), which the collision monitor, the figures and the costmap start from.
KOBUKI_RADIUS = 0.176
#: The costmap's footprint_padding (m): the 7.4 cm safety margin the planning grid has always
#: grown obstacles by beyond the Kobuki's radius. The padded footprint's inscribed radius is
#: KOBUKI_RADIUS + FOOTPRINT_PADDING = 0.25 m exactly, so every figure stays as it was.
FOOTPRINT_PADDING = 0.074
#: Obstacles grow by this for planning (m): the inscribed radius of the Kobuki's padded
#: footprint (robot_radius 0.176 + footprint_padding 0.074). Not a setting of its own: a costmap
#: derives it from the footprint; kept for the code that still reads it.
INFLATION_RADIUS = KOBUKI_RADIUS + FOOTPRINT_PADDING
#: Planning grid cell (m), as in the paper's Figures 10 and 16.
PLANNING_RESOLUTION = 0.1
#: How far costmap_2d-style inflation costs reach (m) and how fast they decay (1/m):
#: costmap_2d's own defaults (Nav2 keeps 0.55 m and uses 3.0 for the factor).
COST_INFLATION_RADIUS = 0.55
COST_SCALING_FACTOR = 10.0
