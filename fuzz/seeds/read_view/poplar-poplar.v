/* The twig from the front, the sun low behind it, shining through the leaves. */
material modules: on
function: poplarWidth.func
contour: 1 leaf.con
contour sides: 12
/* An invisible texture fitted once along each blade: v runs 0 to 1 from base to tip, as
   the width function and the venation read it. */
texture: F: space.png I: T: 1
initial line width: 0.05 cylinders
line style: cylinder
viewpoint: 0.2,2.7,-5.6
view reference point: 0.2,2.7,0
projection: perspective
viewing angle: 44
render mode: shaded
background color: 0.05 0.06 0.09
light: V: 0.15 0.35 1 D: 1 1 1
