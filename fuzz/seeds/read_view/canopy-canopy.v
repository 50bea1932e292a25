/* View of the canopy: perspective, shaded cylinders, leaves two-sided. */
angle increment: 30
initial color: 1 1
initial line width: 1.2 cylinders
line style: cylinder
contour sides: 8
contour: 1 leaf.con
viewpoint: 10,7.5,15
view reference point: 0,5.5,0
projection: perspective
viewing angle: 40
render mode: shaded
light direction: 0.4,1,0.6
