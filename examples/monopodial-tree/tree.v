initial color: 1
line style: cylinder
viewpoint: 0,4,30
view reference point: 0,4,0
projection: perspective
