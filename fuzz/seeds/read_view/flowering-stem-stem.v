/* View of the flowering stem: shaded generalized cylinders and surfaces. */
angle increment: 30
initial color: 1
initial line width: 0.6 cylinders
line style: cylinder
contour sides: 12
contour: 1 leaf.con
surface: p petal.s 1
viewpoint: 0,22,40
view reference point: 0,7,0
projection: parallel
scale factor: 0.9
render mode: shaded
light direction: 1,1,1
