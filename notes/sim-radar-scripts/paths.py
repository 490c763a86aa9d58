import pickle, sys, numpy as np
import metamoran.sim.radar_signal.tones as rs
ranks=[]; o=rs._chebyshev_lagrange
def spy(p, nodes): ranks.append(len(nodes)); return o(p, nodes)
rs._chebyshev_lagrange = spy
blocks=[0]; ob=rs._drifting_block
def bspy(*a, **k): blocks[0]+=1; return ob(*a, **k)
rs._drifting_block = bspy
for f in sys.argv[1:]:
    for c in pickle.load(open(f,'rb')):
        if c['chirp_rate'] is None: continue
        ranks.clear(); blocks[0]=0
        rs._sum_tones(c['amplitude'], c['omega'], c['n_samples'], c['chirp_rate'], **c['kw'])
        print(f.split('/')[-1], c['amplitude'].shape, "blocks", blocks[0], "low-rank blocks", len(ranks), "ranks", sorted(set(ranks)))
