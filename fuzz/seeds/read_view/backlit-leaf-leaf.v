/* View of the backlit leaf: the camera in front of the blade, the sun behind it. */
material modules: on
initial line width: 0.08 cylinders
line style: cylinder
contour sides: 12
contour: 1 leaf.con
viewpoint: -12,4,0
view reference point: 0,3.6,0
projection: perspective
viewing angle: 38
render mode: shaded
background color: 0.02 0.025 0.035
light: V: 1 0.35 0 D: 1 1 1
