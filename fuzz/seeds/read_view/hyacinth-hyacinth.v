/* The leaves from the front and a little above, lit from the camera's side. */
material modules: on
function: leafWidth.func
contour: 1 leaf.con
contour sides: 12
/* An invisible texture fitted once along each blade: v runs 0 to 1 from base to tip. */
texture: F: space.png I: T: 1
line style: cylinder
viewpoint: -1.5,4,7
view reference point: 0,3.2,0
projection: perspective
viewing angle: 50
render mode: shaded
background color: 0.03 0.04 0.06
light: V: -0.4 0.8 1 D: 1 1 1
