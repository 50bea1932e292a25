/* The branches against a dark background, the sun low behind them. */
material modules: on
function: leafWidth.func
contour: 1 leaf.con
contour sides: 10
hair: fuzz.hair
antialiasing: on
texture: F: space.png I: T: 1
line style: cylinder
viewpoint: 0.1,1.6,-4.6
view reference point: 0.15,1.4,0
projection: perspective
viewing angle: 40
render mode: shaded
background color: 0.02 0.025 0.03
light: V: 0.1 0.35 1 D: 1 1 1
