# %% [markdown]
# # A consolidation wave from Python
#
# Deposit a loose bed, anneal it (the amplitude ramped up by a step per shake), follow the
# in-plane hexagonal order of each layer as it spreads up from the base, and draw the bed
# coloured by psi6.  Every call runs the C code of `granwave sim` / `analyze` / `render`,
# so the trajectory here is byte for byte `granwave sim anneal` with the same seed.
#
# Run as a script (`python3 samples/python/wave.py`: a 400-sphere bed and a 45-shake ramp,
# about two seconds -- too small and too short for a wave, it shows the machinery; `--full`
# is the seed's run, 1300 spheres and 1425 shakes, several minutes) or open it in Jupyter /
# VS Code, where the `# %%` markers are cells.  Needs PYTHONPATH=<build>/python.

# %%
import argparse
import os

import granwave

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("--full", action="store_true", help="the seed's bed (N = 1300, 10 x 10)")
ap.add_argument("-o", "--out", default="out/python", help="folder for run.xyz and wave.png")
args, _ = ap.parse_known_args()  # a notebook kernel passes its own arguments
os.makedirs(args.out, exist_ok=True)
if args.full:  # the seed's anneal (samples/fig4 runs the same through `granwave figure`)
    N, BOX, RAMP, STEP, EVERY = 1300, (10, 10), (0.05, 1.0, 0.05, 1.0), 0.002, 25
else:
    N, BOX, RAMP, STEP, EVERY = 400, (6, 6), (0.05, 0.5), 0.01, 5

# %% [markdown]
# ## Deposit and anneal
# `deposit` and `anneal` take the options of `granwave sim deposit|anneal`, with the same
# names and defaults; `out=` writes the trajectory and its per-shake log (run.csv).

# %%
bed = granwave.deposit(N, box=BOX, seed=4)
print(bed, "central phi", bed.info["phi_central"])
run = granwave.anneal(bed, ramp=RAMP, step=STEP, every=EVERY, seed=4,
                      out=os.path.join(args.out, "run.xyz"))
frames = list(run)
print(len(frames), "frames, A from", frames[0].amplitude, "to", frames[-1].amplitude)

# %% [markdown]
# ## Layer psi6, the ordered front and the consolidation front
# `layers` gives the rows of `granwave analyze order --layers` for one frame: per slab one
# diameter thick, the class fractions and the in-plane order psi6 (local: the mean |psi6| of
# the slab's spheres).  `order_summary` gives `analyze order --summary` per frame, with the
# ordered front (the top of the run of ordered layers from the base) and its speed;
# `front` fits the consolidation front of `analyze front` (a smooth step in the layer
# packing fraction).  All of them are the command line's numbers.

# %%
summary = granwave.order_summary(frames, front_by="solid")
fronts = granwave.front(frames)


def height(h, why):
    """A front's height, or why there is none (the fast run's bed is too small for one)."""
    return "%6.2f" % h if h == h else "(" + why + ")"


print("shake      A   phi   psi6 of the first layers    ordered front / consolidation front")
for k in sorted(set(range(0, len(frames), max(1, len(frames) // 8))) | {len(frames) - 1}):
    f = frames[k]
    psi6 = granwave.layers(f, fields="q6")["psi6_local"]
    phi = granwave.bulk(f)["phi"]
    print("%5d  %.3f  %.3f  %s    %s / %s"
          % (f.shake, f.amplitude, phi, " ".join("%.2f" % v for v in psi6[:5]),
             height(summary["ordered_h"][k], summary["ordered_why"][k]),
             height(fronts["h"][k], fronts["note"][k])))

# %% [markdown]
# ## Pictures
# `render` gives an RGBA numpy array (h x w x 4); a list of frames is a strip side by side.
# In Jupyter, `IPython.display.Image(path)` shows the PNG inline.

# %%
pick = [frames[0], frames[len(frames) // 2], frames[-1]]
img = granwave.render(pick, color="psi6", width=240, height=480, range=(0, 1), colorbar=True,
                      labels=["A = %.2f" % f.amplitude for f in pick], title="|psi6|")
png = os.path.join(args.out, "wave.png")
granwave.write_png(png, img)
print("wrote", png, img.shape)
try:
    from IPython.display import Image, display
    if get_ipython() is not None:  # noqa: F821 -- defined inside IPython only
        display(Image(png))
except (ImportError, NameError):
    pass
