/* The daylily from the front, a little above, the sun low behind the leaves. */
material modules: on
function: leafWidth.func
contour: 1 leaf.con
contour sides: 12
/* An invisible texture fitted once along each blade: v runs 0 to 1 from base to tip, as
   the width function and the veins read it. */
texture: F: space.png I: T: 1
initial line width: 0.08 cylinders
line style: cylinder
viewpoint: 1.2,4.2,-4.5
view reference point: 0.3,3.0,1.5
projection: perspective
viewing angle: 45
render mode: shaded
background color: 0.03 0.04 0.06
light: V: 0.2 0.45 1 D: 1 1 1
