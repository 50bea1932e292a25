/* View for the bush: a 22.5 degree default angle, shaded cylinders. */
angle increment: 22.5
initial color: 2
initial line width: 0.4
line style: cylinder
viewpoint: 0,10,60
view reference point: 0,10,0
projection: perspective
