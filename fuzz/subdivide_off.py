# SPDX-License-Identifier: GPL-3.0-or-later
# Large-input generator for docs/HARDENING.md: n-fold edge subdivision of an OFF triangle mesh
# (each triangle -> n*n, shared edges split once so a closed mesh stays closed).
# Usage: python3 fuzz/subdivide_off.py data/man/man.off N /tmp/manN.off
import sys
src, n, dst = sys.argv[1], int(sys.argv[2]), sys.argv[3]
tok = open(src).read().split()
assert tok[0].endswith('OFF')
nv, nf = int(tok[1]), int(tok[2]); p = 4
V = [tuple(float(x) for x in tok[p+3*i:p+3*i+3]) for i in range(nv)]; p += 3*nv
F = []
for i in range(nf):
    k = int(tok[p]); F.append(tuple(int(x) for x in tok[p+1:p+1+k])); p += 1+k
out = list(V); edge = {}
def lerp(a, b, t): return tuple(a[i]*(1-t)+b[i]*t for i in range(3))
def edge_pts(a, b):
    key = (min(a,b), max(a,b))
    if key not in edge:
        ids = []
        for k in range(1, n):
            out.append(lerp(V[key[0]], V[key[1]], k/n)); ids.append(len(out)-1)
        edge[key] = ids
    ids = edge[key]
    return ids if a < b else ids[::-1]
T = []
for (a, b, c) in F:
    # grid point (i, j): i steps along a->b, j along a->c, i+j <= n
    g = {}
    g[(0,0)] = a; g[(n,0)] = b; g[(0,n)] = c
    for k, v in enumerate(edge_pts(a, b), 1): g[(k,0)] = v
    for k, v in enumerate(edge_pts(a, c), 1): g[(0,k)] = v
    for k, v in enumerate(edge_pts(b, c), 1): g[(n-k,k)] = v
    for i in range(1, n):
        for j in range(1, n-i):
            pa, pb, pc = V[a], V[b], V[c]
            u, w = i/n, j/n
            out.append(tuple(pa[d]*(1-u-w)+pb[d]*u+pc[d]*w for d in range(3))); g[(i,j)] = len(out)-1
    for i in range(n):
        for j in range(n-i):
            T.append((g[(i,j)], g[(i+1,j)], g[(i,j+1)]))
            if i+j < n-1: T.append((g[(i+1,j)], g[(i+1,j+1)], g[(i,j+1)]))
with open(dst, 'w') as f:
    f.write('OFF\n%d %d 0\n' % (len(out), len(T)))
    f.write(''.join('%.7g %.7g %.7g\n' % v for v in out))
    f.write(''.join('3 %d %d %d\n' % t for t in T))
print(dst, len(out), len(T))
