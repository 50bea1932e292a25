angle increment: 30
line style: cylinder
initial line width: 0.2
scale factor: 0.9
