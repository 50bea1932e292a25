/* View of the gradient cylinder (thesis Fig. 4.4). */
function: specular.func
material modules: on
line style: cylinder
contour sides: 16
viewpoint: 0,50,250
view reference point: 0,50,0
projection: perspective
