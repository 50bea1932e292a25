/* View of the hairy cylinder (thesis Fig. 7.4). */
function: length.func
function: incline.func
function: density.func
hair: straight.hair:0.5 curly.hair:0.5
antialiasing: on
line style: cylinder
contour sides: 16
scale factor: 0.9
