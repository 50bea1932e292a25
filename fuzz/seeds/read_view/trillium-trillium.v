/* The flower from above and in front, the sun high on the left. */
material modules: on
function: petalWidth.func
function: leafWidth.func
function: sepalWidth.func
contour: 1 blade.con
contour sides: 12
/* An invisible texture fitted once along each blade: v runs 0 to 1 from base to tip, as
   the width functions and the venation read it. */
texture: F: space.png I: T: 1
initial line width: 0.05 cylinders
line style: cylinder
viewpoint: 0.0,6.6,-4.2
view reference point: 0.0,2.55,-0.2
projection: perspective
viewing angle: 40
render mode: shaded
background color: 0.05 0.06 0.05
light: V: -0.5 1 -0.6 D: 1 1 1
