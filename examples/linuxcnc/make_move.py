"""Write move.txt for simulated_loop.hal: the Table I move at 4 kHz, 20 samples of rest before
it and 400 after, one line per period: the acceleration [m/s^2], the position command [m] and
the sample number. The position is the one the held accelerations give (block I of Fig. 8,
snapff.zoh_position): how a rigid body moves under m a held over each period, so the command
and the acceleration feedforward agree (the planner's own position, sampled, differs from it by
up to some ts^2 j / 12, micrometres here, which the loop would show as servo error)."""
import snapff

move = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3)
s = move.sample(pre=20, post=400)
position = snapff.zoh_position(s.acceleration, move.ts)
with open("move.txt", "w") as f:
    for k, (a, p) in enumerate(zip(s.acceleration, position)):
        f.write("%.17g %.17g %d\n" % (a, p, k + 1))
