/* The plant from the side and above, the sun behind it on the right. */
material modules: on
function: leafletWidth.func
function: budWidth.func
function: wrap.func
contour: 1 leaflet.con
contour sides: 12
hair: straight.hair:0.6 curved.hair:0.4
antialiasing: on
texture: F: space.png I: T: 1
line style: cylinder
viewpoint: 0.4,2.6,-3.6
view reference point: 0,0.6,0
projection: perspective
viewing angle: 44
render mode: shaded
background color: 0.05 0.06 0.07
light: V: 0.5 0.7 0.8 D: 1 1 1
