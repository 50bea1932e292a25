angle increment: 30
line style: cylinder
initial line width: 0.2
