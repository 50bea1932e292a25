/* View of the poppy: material modules on, the bundled shader descriptions. */
material modules: on
angle increment: 30
initial color: 1
initial line width: 0.16 cylinders
line style: cylinder
contour sides: 12
surface: p petal.s 1
viewpoint: 0,7.2,7.5
view reference point: 0,6.0,0
projection: perspective
viewing angle: 38
render mode: shaded
background color: 0.02 0.025 0.035
