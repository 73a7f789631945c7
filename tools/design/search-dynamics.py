#!/usr/bin/env python3
"""dsearch.py SPEC.json : (1+2) local search in the dynamics.
SPEC: {"scenario":..., "keys":{"k":[lo,hi],...}, "fixed":["k=v",...],
       "evals":[["contact.friction=1.0"],["contact.friction=0.9"],...], "seeds":[0], "iters":N, "out":"best.json",
       "start":{...} optional, "weights":[...] optional}
score = sum over evals of (success ? 1000 + 0 : failure_time) (maximise)."""
import sys, json, subprocess, random, re
from concurrent.futures import ThreadPoolExecutor
import os
HEX=os.environ.get('HEXCLIMB',os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),'build','hexclimb'))
spec=json.load(open(sys.argv[1])); sc=spec['scenario']; keys=spec['keys']; fixed=spec.get('fixed',[])
evals=spec['evals']; w=spec.get('weights',[1]*len(evals)); rng=random.Random(spec.get('rng',1))
def cur_defaults():
    cmd=[HEX,'params',sc]
    for f in fixed: cmd+=['--set',f]
    out=subprocess.run(cmd,capture_output=True,text=True).stdout
    d={}
    for line in out.splitlines():
        p=line.split()
        if len(p)>=2 and p[0] in keys: d[p[0]]=float(p[1])
    return d
def sim(x,ev):
    cmd=[HEX,'sim',sc,'--json']
    for f in fixed+ev:
        if f.startswith('seed='): cmd+=['--seed',f[5:]]
        else: cmd+=['--set',f]
    for k,v in x.items(): cmd+=['--set',f'{k}={v:.5f}']
    o=subprocess.run(cmd,capture_output=True,text=True)
    try: d=json.loads(o.stdout)
    except Exception: return 0,'ERR'
    if d['success']: return 1000,'OK'
    return d['failure_time_s'] or 0, f"{d['failure_mode']} {d['failure_stage']} {d['failure_time_s']:.2f}"
pool=ThreadPoolExecutor(2)
CLR=spec.get('min_clearance',0)
def clearance(x):
    cmd=[HEX,'check',sc]
    for f in fixed: cmd+=['--set',f]
    for k,v in x.items(): cmd+=['--set',f'{k}={v:.5f}']
    out=subprocess.run(cmd,capture_output=True,text=True).stdout
    m=1.0
    for line in out.splitlines():
        g=re.search(r'deg\s+\S+\s+([-\d.]+) m\s+(.*)',line)
        if g and 'thigh - body' not in g.group(2): m=min(m,float(g.group(1)))
    return m
def score(x):
    if CLR>0:
        c=clearance(x)
        if c<CLR: return -1000+1000*c, [f'clearance {c:.4f}']
    res=list(pool.map(lambda ev: sim(x,ev), evals))
    return sum(wi*r[0] for wi,r in zip(w,res)), [r[1] for r in res]
x=cur_defaults(); x.update(spec.get('start',{}))
best=(score(x),x); print('start',best[0],flush=True)
target=sum(w)*1000
scale=spec.get('scale',0.08)
for it in range(spec.get('iters',100)):
    if best[0][0]>=target: break
    y=dict(best[1])
    for k in rng.sample(list(keys),min(len(keys),rng.randint(1,3))):
        lo,hi=keys[k]; y[k]=min(hi,max(lo,y[k]+rng.gauss(0,scale*(hi-lo))))
    s=score(y)
    if s[0]>=best[0][0]:
        if s[0]>best[0][0]: print(it,round(s[0],2),s[1],{k:round(v,4) for k,v in y.items()},flush=True)
        best=(s,y); json.dump(y,open(spec.get('out','best.json'),'w'),indent=1)
print('final',best[0]); print(json.dumps(best[1],indent=1))
