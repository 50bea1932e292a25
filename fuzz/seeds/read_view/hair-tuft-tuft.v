/* The tuft from the side, lit by a light above and in front. */
material modules: on
hair: bent.hair
antialiasing: on
contour sides: 16
line style: cylinder
viewpoint: 0,0.7,-2.6
view reference point: 0,0.55,0
projection: perspective
viewing angle: 40
render mode: shaded
background color: 0.1 0.1 0.12
light: V: -0.4 0.8 -0.6 D: 1 1 1
