/* View of the monopodial tree. Its widths !(w) start at 10 as in The Algorithmic
   Beauty of Plants, where they are pixels: pixel lines (drawn as tubes that many
   pixels wide) keep the tree slender at any image size. */
initial color: 1
line style: pixel
viewpoint: 0,12,30
view reference point: 0,2.5,0
projection: parallel
scale factor: 0.9
