/* The two blades end on, from in front. */
material modules: on
function: wrap.func
contour: 1 leaf.con
contour sides: 16
hair: straight.hair
antialiasing: on
line style: cylinder
viewpoint: 0,0.35,-3.6
view reference point: 0,0,0
projection: perspective
viewing angle: 30
render mode: shaded
background color: 0.12 0.13 0.15
light: V: -0.4 1 -0.6 D: 1 1 1
