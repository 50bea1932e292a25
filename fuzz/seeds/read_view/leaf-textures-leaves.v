/* The four leaves from the front, the board behind them, the sun behind the camera. */
material modules: on
contour: 1 leaf.con
contour: 2 board.con
contour sides: 12
texture: F: space.png I: T: 1
line style: cylinder
viewpoint: -16,2.4,0
view reference point: 0,2.4,0
projection: perspective
viewing angle: 44
background color: 0.03 0.04 0.06
light: V: -1 0.6 -0.4 D: 1 1 1
