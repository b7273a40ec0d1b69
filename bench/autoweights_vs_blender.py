#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Bone heat (chimera) against Blender's automatic weights, side by side in one run.

    python3 bench/autoweights_vs_blender.py --build build [--repeat 3] [--out docs/BENCHMARKS_weights.md]
                                            [--json FILE]   (the results for bench/report.py)

Needs the build made with -DCHIMERA_BENCH=ON (bench_autoweights) and `blender` on PATH; without
Blender it says so and exits 0. For each case both tools get the same OBJ and the same bone segments
(chimera's, from bench_autoweights --bones-out) and are timed N times each; only bone_heat() and only
parent_set(type='ARMATURE_AUTO') are timed. Plain Python, no numpy needed.

Cases: (a) the validators' 20k-triangle cylinder (make_obj.py, reproduced here) with a 3-joint chain
along +Z, (b) data/man/man.off normalized to the canonical frame with the humanoid auto-rig,
(c) data/camel/camel.off with the quadruped auto-rig.
"""
import argparse
import datetime
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cylinder_obj(path):
    # ../shared/validators/make_obj.py: closed cylinder along +Z, radius 0.25, height 3, 100x100 quads.
    nu, nv, r, h = 100, 100, 0.25, 3.0
    ph = [k * 2 * math.pi / nu for k in range(nu)]
    zs = [h * i / nv for i in range(nv + 1)]
    V = [(r * math.cos(p), r * math.sin(p), z) for z in zs for p in ph] + [(0, 0, 0), (0, 0, h)]
    idx = lambda i, j: i * nu + (j % nu) + 1
    F = []
    for i in range(nv):
        for j in range(nu):
            a, b, c, d = idx(i, j), idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j)
            F += [(a, b, c), (a, c, d)]
    bot, top = len(V) - 1, len(V)
    F += [(bot, idx(0, j + 1), idx(0, j)) for j in range(nu)] + [(top, idx(nv, j), idx(nv, j + 1)) for j in range(nu)]
    with open(path, 'w') as f:
        f.writelines('v %.6f %.6f %.6f\n' % v for v in V)
        f.writelines('f %d %d %d\n' % t for t in F)


def read_off(path):
    tok = open(path).read().split()
    if tok[0] != 'OFF':
        raise ValueError(path + ': not an OFF file')
    nv, nf = int(tok[1]), int(tok[2])
    V = [tuple(float(x) for x in tok[4 + 3 * i:7 + 3 * i]) for i in range(nv)]
    i, F = 4 + 3 * nv, []
    for _ in range(nf):
        k = int(tok[i])
        poly = [int(x) for x in tok[i + 1:i + 1 + k]]
        F += [(poly[0], poly[q], poly[q + 1]) for q in range(1, k - 1)]
        i += 1 + k
    return V, F


def normalized_obj(off, rows, path):
    # tests/rig/test_autorig.cpp load_normalized: rotate into +Y up / +Z forward, centre x and z,
    # rest on y = 0. Written with all digits so that both tools read the same positions.
    V, F = read_off(off)
    V = [tuple(sum(rows[a][b] * p[b] for b in range(3)) for a in range(3)) for p in V]
    lo = [min(p[a] for p in V) for a in range(3)]
    hi = [max(p[a] for p in V) for a in range(3)]
    shift = (0.5 * (lo[0] + hi[0]), lo[1], 0.5 * (lo[2] + hi[2]))
    with open(path, 'w') as f:
        f.writelines('v %.17g %.17g %.17g\n' % tuple(p[a] - shift[a] for a in range(3)) for p in V)
        f.writelines('f %d %d %d\n' % (a + 1, b + 1, c + 1) for a, b, c in F)


def obj_positions(path):
    return [tuple(float(x) for x in line.split()[1:4]) for line in open(path) if line.startswith('v ')]


def read_csv(path):
    with open(path) as f:
        names = f.readline().strip().split(',')
        return names, [[float(x) for x in line.split(',')] for line in f if line.strip()]


def last_json(text, prefix=''):
    for line in reversed(text.splitlines()):
        if line.startswith(prefix + '{'):
            return json.loads(line[len(prefix):])
    raise RuntimeError('no JSON result line in the output:\n' + text[-2000:])


def compare(wc, wb, names=None):
    """Mean over vertices of 0.5 * sum_j |w_c - w_b| (Blender's rows normalized; rows Blender left
    empty excluded and counted), plain mean over all entries, share of equal dominant joints."""
    half_l1, entries, agree, n, empty, worst = 0.0, 0.0, 0, 0, 0, 0.0
    pairs = {}
    for rc, rb in zip(wc, wb):
        s = sum(rb)
        if s <= 0:
            empty += 1
            continue
        rb = [w / s for w in rb]
        d = sum(abs(a - b) for a, b in zip(rc, rb))
        half_l1 += 0.5 * d
        worst = max(worst, 0.5 * d)
        entries += d
        jc, jb = max(range(len(rc)), key=rc.__getitem__), max(range(len(rb)), key=rb.__getitem__)
        agree += jc == jb
        if jc != jb and names:
            pairs[(names[jc], names[jb])] = pairs.get((names[jc], names[jb]), 0) + 1
        n += 1
    nj = len(wc[0]) if wc else 1
    return {'mean_half_l1': half_l1 / max(n, 1), 'mean_abs_entry': entries / max(n * nj, 1),
            'max_half_l1': worst, 'dominant_agree': agree / max(n, 1), 'blender_empty_rows': empty,
            'disagree_top': sorted(pairs.items(), key=lambda kv: -kv[1])[:4]}


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        raise RuntimeError('failed (%d): %s\n%s\n%s' % (p.returncode, ' '.join(cmd), p.stdout[-3000:], p.stderr[-3000:]))
    return p.stdout


def machine():
    model, ncpu = '', os.cpu_count()
    try:
        ncpu = int(subprocess.run(['nproc'], capture_output=True, text=True).stdout.strip())
        for line in subprocess.run(['lscpu'], capture_output=True, text=True).stdout.splitlines():
            if line.startswith('Model name'):
                model = line.split(':', 1)[1].strip()
    except OSError:
        model = platform.processor()
    return ncpu, model


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--build', default='build', help='CMake build directory (configured with -DCHIMERA_BENCH=ON)')
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--out', default=os.path.join(ROOT, 'docs', 'BENCHMARKS_weights.md'))
    ap.add_argument('--json', help='also write the per-case results as JSON (bench/report.py reads it)')
    ap.add_argument('--work', help='keep the intermediate files here (default: a temporary directory)')
    ap.add_argument('--cases', default='cylinder,man,camel')
    ap.add_argument('--sweep-c', default='2,4,6',
                    help='also compare chimera with these BoneHeatOptions::heat_constant values (untimed, one run each)')
    ap.add_argument('--blender-size', type=float, default=10.0,
                    help='Blender gets the mesh and bones scaled to this bounding-box diagonal (0: as is)')
    a = ap.parse_args()

    blender = shutil.which('blender')
    if not blender:
        print('autoweights_vs_blender: blender is not on PATH; skipping the comparison '
              '(apt-get install -y --no-install-recommends blender)')
        return 0
    exe = None
    for cand in ('bench/bench_autoweights', 'bench_autoweights'):
        p = os.path.join(a.build, cand)
        if os.path.isfile(p) and os.access(p, os.X_OK):
            exe = p
    if not exe:
        print('autoweights_vs_blender: no bench_autoweights in %s; build with -DCHIMERA_BENCH=ON '
              '(ninja -C %s bench_autoweights)' % (a.build, a.build), file=sys.stderr)
        return 1
    blender_script = os.path.join(ROOT, 'bench', 'autoweights_blender.py')
    work = a.work or tempfile.mkdtemp(prefix='autoweights_')
    os.makedirs(work, exist_ok=True)

    man_rows = ((1, 0, 0), (0, 0, 1), (0, -1, 0))   # man.off is Z up
    identity = ((1, 0, 0), (0, 1, 0), (0, 0, 1))
    cases = {
        'cylinder': ('cylinder 20k, 3-joint chain', None, None, 'chain'),
        'man': ('man.off, humanoid auto-rig', 'man/man.off', man_rows, 'humanoid'),
        'camel': ('camel.off, quadruped auto-rig', 'camel/camel.off', identity, 'quadruped'),
    }
    results = []
    for key in a.cases.split(','):
        title, off, rows, rig = cases[key]
        obj = os.path.join(work, key + '.obj')
        if off is None:
            cylinder_obj(obj)
        else:
            normalized_obj(os.path.join(ROOT, 'data', off), rows, obj)
        wc_path, wb_path = os.path.join(work, key + '.chimera.csv'), os.path.join(work, key + '.blender.csv')
        bones = os.path.join(work, key + '.bones.json')
        cmd = [exe, obj]
        if rig == 'chain':
            skel = os.path.join(work, key + '.skeleton.json')
            with open(skel, 'w') as f:
                json.dump({'joints': [{'name': 'bone%d' % i, 'parent': i - 1, 'head': [0, 0, float(i)]} for i in range(3)]}, f)
            cmd += [skel]
        else:
            cmd += ['--autorig', rig, '--skeleton-out', os.path.join(work, key + '.skeleton.json')]
        cmd += [wc_path, '--repeat', str(a.repeat), '--bones-out', bones]
        print('[%s] chimera: %s' % (key, ' '.join(cmd)), flush=True)
        c = last_json(run(cmd))
        # Blender's heat solver has absolute tolerances: on man.off (1 unit tall) it fails for every bone
        # and leaves the mesh unweighted. Heat weights do not depend on scale (the cotangent Laplacian
        # and M H are invariant), so Blender gets a copy scaled up, as its users are told to do.
        P = obj_positions(obj)
        diag = math.dist([min(p[k] for p in P) for k in range(3)], [max(p[k] for p in P) for k in range(3)])
        scale = a.blender_size / diag if a.blender_size > 0 else 1.0
        bcmd = [blender, '-b', '--factory-startup', '--python-exit-code', '1', '--python', blender_script, '--',
                obj, bones, wb_path, '--repeat', str(a.repeat), '--scale', '%.9g' % scale]
        print('[%s] blender: %s' % (key, ' '.join(bcmd)), flush=True)
        bout = run(bcmd)
        b = last_json(bout, 'AUTOWEIGHTS_JSON ')
        warnings = sorted({l.strip() for l in bout.splitlines() if 'Bone Heat' in l or l.startswith(('Warning', 'Error'))})

        names_c, wc = read_csv(wc_path)
        names_b, wb = read_csv(wb_path)
        if names_c != names_b or len(wc) != len(wb):
            raise RuntimeError('%s: the weight tables do not match (%d x %d vs %d x %d)' %
                               (key, len(wc), len(names_c), len(wb), len(names_b)))
        Pb = [tuple(float(x) for x in l.split(',')) for l in open(wb_path + '.verts.csv')]
        if len(P) != len(Pb) or len(P) != c['vertices']:
            raise RuntimeError('%s: vertex counts differ: file %d, chimera %d, Blender %d' % (key, len(P), c['vertices'], len(Pb)))
        order_err = max(max(abs(p - q) for p, q in zip(u, w)) for u, w in zip(P, Pb))
        if order_err > 1e-5 * diag:
            raise RuntimeError('%s: Blender reordered the vertices (max position difference %g)' % (key, order_err))
        m = compare(wc, wb, names_c)
        # How much of the difference is the heat constant: c = 1 is Pinocchio's, Blender's
        # area-normalized system is not scaled the same way.
        sweep = []
        for cval in [float(x) for x in a.sweep_c.split(',') if x.strip()]:
            ws_path = os.path.join(work, '%s.chimera.c%g.csv' % (key, cval))
            scmd = [exe, obj, os.path.join(work, key + '.skeleton.json'), ws_path, '--repeat', '1', '--heat-constant', '%g' % cval]
            run(scmd)
            sweep.append((cval, compare(read_csv(ws_path)[1], wb)))
        # The rule before hidden vertices diffused: nearest visible bone, however far, else the nearest.
        ws_path = os.path.join(work, '%s.chimera.keep_hidden.csv' % key)
        kout = last_json(run([exe, obj, os.path.join(work, key + '.skeleton.json'), ws_path, '--repeat', '1', '--keep-hidden']))
        keep = (kout['stats']['fallback_vertices'], compare(read_csv(ws_path)[1], wb))
        r = {'case': key, 'title': title, 'chimera': c, 'blender': b, 'metrics': m, 'warnings': warnings, 'sweep': sweep, 'keep': keep,
             'order_err': order_err}
        results.append(r)
        print('[%s] chimera %.0f ms, Blender %.0f ms, mean 1/2 L1 %.4f, dominant agree %.3f' %
              (key, c['ms_median'], b['ms_median'], m['mean_half_l1'], m['dominant_agree']), flush=True)

    ncpu, model = machine()
    date = datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')
    bver = results[0]['blender']['blender'] if results else '?'
    lines = [
        '# Bone heat against Blender automatic weights',
        '',
        'Both tools weigh the same OBJ with the same bone segments (chimera\'s `heat_bone_segments`, one Blender',
        'bone per segment; a joint\'s Blender column sums its bones\' vertex groups). Timed: only `bone_heat()`',
        '(wall clock, BVH build included) and only `bpy.ops.object.parent_set(type=\'ARMATURE_AUTO\')`; median of',
        '%d runs each, in one run of the script ("CPU ratio": the same with CPU time of all threads). Quality: Blender\'s rows are normalized to sum 1, then' % a.repeat,
        '"mean ½L1" is the mean over vertices of ½·Σ_j |w_chimera − w_blender| (0 = identical, 1 = disjoint),',
        '"mean |Δw|" the plain mean over all #V×#J entries, "dominant" the share of vertices whose largest',
        'weight is on the same joint. Blender gets the mesh and bones scaled to a bounding-box diagonal of %g' % a.blender_size,
        'units (heat weights are scale invariant; unscaled, Blender\'s solver fails on man.off, 1 unit tall, and',
        'leaves it unweighted).',
        '',
        '| case | triangles | joints | chimera ms | Blender ms | Blender / chimera | CPU ratio | mean ½L1 | mean \\|Δw\\| | dominant |',
        '|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|',
    ]
    for r in results:
        c, b, m = r['chimera'], r['blender'], r['metrics']
        lines.append('| %s | %d | %d | %.0f | %.0f | %.2f | %.2f | %.4f | %.5f | %.3f |' % (
            r['title'], c['triangles'], c['joints'], c['ms_median'], b['ms_median'],
            b['ms_median'] / c['ms_median'], b['cpu_ms_median'] / max(c['cpu_ms_median'], 1e-9),
            m['mean_half_l1'], m['mean_abs_entry'], m['dominant_agree']))
    lines += ['', 'Details per case:', '']
    for r in results:
        c, b, m, s = r['chimera'], r['blender'], r['metrics'], r['chimera']['stats']
        lines.append('- **%s**: %d vertices, %d Blender bones (mesh and bones scaled by %.3g for Blender)%s. chimera min %.0f ms (runs %s; visibility %.0f, '
                     'factorization %.0f, solves %.0f ms; CPU median %.0f ms; %d solves, factor nnz %d, max %d influences, %d vertices '
                     'whose nearest bone is hidden (no heat source, diffused), %d fallback vertices%s). Blender min %.0f ms (runs %s; CPU median %.0f ms). Max per-vertex ½L1 %.3f; %d vertices Blender left '
                     'unweighted%s.' % (
                         r['title'], c['vertices'], b['bones'], b['scale'],
                         (', point bones not given to Blender: ' + ', '.join(b['skipped_point_bones'])) if b['skipped_point_bones'] else '',
                         c['ms_min'], ', '.join('%.0f' % x for x in c['ms_all']), s['visibility_ms'],
                         s['factorization_ms'], s['solve_ms'], c['cpu_ms_median'], s['solves'], s['factor_nonzeros'], s['max_influences'],
                         s.get('hidden_vertices', 0), s['fallback_vertices'], (', auto-rig %.0f ms, untimed' % c['embed_ms']) if c['embed_ms'] else '',
                         b['ms_min'], ', '.join('%.0f' % x for x in b['ms_all']), b['cpu_ms_median'], m['max_half_l1'], m['blender_empty_rows'],
                         ('; Blender said: ' + ' / '.join(r['warnings'])) if r['warnings'] else ''))
        if m['disagree_top']:
            lines[-1] += ' Most common dominant-joint disagreements (chimera → Blender): ' + ', '.join(
                '%s → %s %d' % (jc, jb, k) for (jc, jb), k in m['disagree_top']) + '.'
        if r.get('keep'):
            lines[-1] += (' Same skeleton, the earlier rule (a hidden nearest bone gives way to the nearest visible one, '
                          'else the nearest; `--keep-hidden`): %d fallback vertices, mean ½L1 %.4f, dominant %.3f.' % (
                              r['keep'][0], r['keep'][1]['mean_half_l1'], r['keep'][1]['dominant_agree']))
        if r['sweep']:
            lines[-1] += ' Same skeleton, chimera with heat_constant c: ' + '; '.join(
                'c = %g: mean ½L1 %.4f, dominant %.3f' % (cv, sm['mean_half_l1'], sm['dominant_agree']) for cv, sm in r['sweep']) + '.'
    lines += [
        '',
        'Hidden bones (measured on man.off with the rays of `nearest_visible_bones`): no ray hits the faces around its',
        'own vertex, and few hit near the bone; the vertices that cannot see their nearest bone sit in a mouth',
        'cavity (the lips), in the ears and eyelids, between curled fingers and separate toes, or where the',
        'embedded bone leaves the skin (collar bones, fists; the camel\'s neck and lips). A winding-number test',
        'instead of "crosses no face" would free 2% of them (self-intersections), and a Pinocchio-style tolerance',
        'of 0.2% of the diagonal outside the volume about 20%, without bringing the weights closer to Blender\'s.',
        'As Baran and Popovic, Pinocchio and Blender do, those vertices get no heat source and take their weights',
        'by diffusion (`BoneHeatOptions::diffuse_hidden`); before, they took the nearest visible bone however much',
        'farther it was, or the nearest bone ("fallback vertices"), which the line "the earlier rule" measures.',
        '',
        'Command: `python3 bench/autoweights_vs_blender.py --build build --repeat %d` (after' % a.repeat,
        '`cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCHIMERA_BENCH=ON && ninja -C build bench_autoweights`).',
        '',
        'Machine: %s CPUs (nproc), %s; shared with other jobs, so absolute times vary from run to run;' % (ncpu, model),
        'the two tools ran back to back on each case. Date: %s. Blender %s.' % (date, bver),
        '',
    ]
    with open(a.out, 'w') as f:
        f.write('\n'.join(lines))
    if a.json:
        with open(a.json, 'w') as f:
            json.dump({'date': date, 'blender_version': bver, 'repeat': a.repeat, 'blender_size': a.blender_size,
                       'cases': results}, f, indent=1)
    print('\n'.join(l for l in lines if l.startswith('|')))
    print('wrote', a.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
