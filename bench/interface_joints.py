#!/usr/bin/python3
"""The joints' tractions in the last snapshot of an FDEM run's series.h5, by radius, for the joints
inside the fracture zone and for those that tie it to the bonded continuum (docs/prediction.md).
The joints are found from the FDEM mesh itself (coincident edges of two triangles; a triangle that
shares a node with another is a continuum one); the tractions follow the intact law of
physics/fdem/joint_law.hpp with the TWC case's penalties and strength.
Usage: /usr/bin/python3 bench/interface_joints.py OUTPUT_DIR   (a run with -output_series_every > 0)"""
import h5py, numpy as np, sys
d=sys.argv[1]; pn,pt,c_,tphi,ft=2.35e11,2.35e12,3.5e6,0.39,0.81e6
f=h5py.File(d+'/series.h5','r')
steps=sorted(f['steps'].keys(), key=int); last=f['steps'][steps[-1]]
X0=f['geometry/vertices'][:][:,:2]; T=f['topology/cells'][:]
x=X0+last['vertex_fields/displacement'][:][:,:2]
ne=len(T); key=lambda p: (round(p[0]*1e9), round(p[1]*1e9))
# element zone: an element is in the zone if none of its nodes is shared with another element
from collections import defaultdict
use=defaultdict(int)
for t in T:
    for n in t: use[n]+=1
shared=np.array([any(use[n]>1 for n in t) for t in T])  # continuum elements share nodes
edges=defaultdict(list)
for e,t in enumerate(T):
    for k in range(3):
        a,b=t[k],t[(k+1)%3]
        edges[tuple(sorted([key(X0[a]),key(X0[b])]))].append((e,a,b))
rows=[]
for kk,lst in edges.items():
    if len(lst)!=2: continue
    (e1,a1,b1),(e2,a2,b2)=lst
    if shared[e1] and shared[e2]: continue   # continuum interior: no joint
    # pair nodes by position: a2 at a1's place
    if key(X0[a2])!=key(X0[a1]): a2,b2=b2,a2
    if a1==a2 and b1==b2: continue
    tx=0.5*(x[b1]-x[a1]+x[b2]-x[a2]); L=np.hypot(*tx); uu=tx/L; nn=np.array([uu[1],-uu[0]])
    A1=0.5*abs(np.cross(X0[T[e1][1]]-X0[T[e1][0]],X0[T[e1][2]]-X0[T[e1][0]])); A2=0.5*abs(np.cross(X0[T[e2][1]]-X0[T[e2][0]],X0[T[e2][2]]-X0[T[e2][0]]))
    h=0.5*(np.sqrt(2*A1)+np.sqrt(2*A2))
    mid=0.25*(X0[a1]+X0[b1]+X0[a2]+X0[b2]); r=np.hypot(*mid)
    for (p,q) in ((a1,a2),(b1,b2)):
        dd=x[q]-x[p]; delta=dd@nn; slip=dd@uu
        sig=pn*delta/h if delta<0 else min(pn*delta/h, ft); tau=pt*slip/h
        fs=c_ - min(sig,0)*tphi
        rows.append((r, shared[e1]!=shared[e2], sig, tau, abs(tau)/fs, delta, slip, h))
R=np.array(rows)
for lo,hi in [(9.5,12),(12,18),(18,23),(23,25.2),(25.2,27),(27,40)]:
    for itf in (0,1):
        m=(R[:,0]*1e3>=lo)&(R[:,0]*1e3<hi)&(R[:,1]==itf)
        if m.sum()==0: continue
        print(f"{lo:5.1f}-{hi:4.1f} {'interface' if itf else 'zone     '} n={m.sum():4d} sigma[MPa] {R[m,2].min()/1e6:+.2f}..{R[m,2].max()/1e6:+.2f}  tau max {np.abs(R[m,3]).max()/1e6:.2f}  tau/fs max {R[m,4].max():.3f}")
