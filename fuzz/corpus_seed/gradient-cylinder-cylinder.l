/* The thesis's Algorithm 1 (Fuhrer 2005, §4.5, Fig. 4.4): a generalized cylinder that
	goes from green to red, with a specular highlight past its middle read from a
	function. Material modules @Mt create a material at every turtle step: the GL
	shader for the preview renderer and phong for the path tracer. Transcribed for
	sprig; the thesis reuses `s` for the specular value, here it is `sp` so that the
	step position is kept. */

#define l 100     /* length of axis */
#define ds 1      /* turtle step */

Lsystem: 1
derivation length: 102
Axiom: ;(1) !(40) @Gs B(0)

B(s) : s <= l {
		relativeDistance = s / l;
		r = relativeDistance;
		g = 1 - relativeDistance;
		sp = func(1, relativeDistance);
	} -->
	@Mt("GL", "%a", r, g, 0, sp, sp, sp, "%h")
	@Mt("phong", "%a", r, g, 0, sp, sp, sp)
	f(ds) @Gc B(s + ds)
B(s) : s > l --> @Ge
endlsystem
