/* The two stems from the front. */
material modules: on
hair: straight.hair:0.5 curly.hair:0.5
antialiasing: on
contour sides: 16
line style: cylinder
viewpoint: 0,1.5,-5.2
view reference point: 0,1.5,0
projection: perspective
viewing angle: 40
render mode: shaded
background color: 0.12 0.13 0.15
light: V: -0.4 0.8 -1 D: 1 1 1
