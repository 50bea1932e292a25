/* The thesis's Algorithm 5 (Fuhrer 2005, §7.3, Fig. 7.4): hair length, incline and
	density change along a generalized cylinder, and two template hairs swap places:
	straight hairs become more likely towards the tip. Transcribed for sprig. */

#define l 10      /* length of axis */
#define ds 1      /* turtle step */

Lsystem: 1
derivation length: 12
Axiom: @Gs @Hf(1) B(0)

B(s) : s <= l {
		relativeDistance = s / l;
		len = func(1, relativeDistance);
		inc = func(2, relativeDistance);
		den = func(3, relativeDistance);
	} -->
	@Hl(len) @Hi(inc) @Hd(den)
	@Hp(relativeDistance, 1 - relativeDistance)
	f(ds) @Gc B(s + ds)
B(s) : s > l --> @Ge
endlsystem
