/* View for the bush: a 22.5 degree default angle, shaded cylinders. The bush is about
   94 units tall (internodes double every step): a parallel view framed on it. */
angle increment: 22.5
initial color: 2
initial line width: 0.4
line style: cylinder
viewpoint: 0,47,60
view reference point: 0,47,0
projection: parallel
scale factor: 0.9
