/* The three croziers from the side, the sun above left, a dark background. */
material modules: on
function: girth.func
hair: scale.hair
antialiasing: on
contour sides: 12
line style: cylinder
viewpoint: 1.1,1.15,-2.1
view reference point: -0.05,0.95,0
projection: perspective
viewing angle: 42
render mode: shaded
background color: 0.06 0.07 0.06
light: V: -0.6 1 -0.4 D: 1 1 1
