/* The crocus from the side and a little above, the sun behind it, a dark background. */
material modules: on
function: tepalWidth.func
contour: 1 tepal.con
contour sides: 10
hair: straight.hair:0.5 wavy.hair:0.3 curly.hair:0.2
antialiasing: on
texture: F: space.png I: T: 1
line style: cylinder
viewpoint: 0.6,2.2,-3.4
view reference point: 0,1.35,0
projection: perspective
viewing angle: 42
render mode: shaded
background color: 0.04 0.045 0.06
light: V: 0.7 0.8 0.45 D: 1 1 1
