/* View of the lupine leaves: material modules on, the bundled shader descriptions. */
material modules: on
angle increment: 30
initial color: 1
initial line width: 0.6 cylinders
line style: cylinder
contour sides: 12
contour: 1 leaf.con
viewpoint: 0,22,40
view reference point: 0,6,0
projection: parallel
scale factor: 0.9
render mode: shaded
light direction: 1,1,1
