/* View of the lilac: material modules on, a sphere light above and to the right. */
material modules: on
angle increment: 30
initial color: 1
initial line width: 0.1 cylinders
line style: cylinder
contour sides: 8
contour: 1 petal.con
contour: 2 leaf.con
viewpoint: 0,7.8,15
view reference point: 0,5.9,0
projection: perspective
viewing angle: 30
render mode: shaded
light: O: 8 14 6 D: 1 1 1
background color: 0.03 0.035 0.05
