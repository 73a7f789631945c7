#!/usr/bin/env python3
"""Search the onto-top keys of the pole climb (pole.top_*) for a programme that
`hexclimb check` passes: a design aid, no dynamics.  A candidate's penalty adds,
over the stages onto_top.1..7 and hold, clearance below 12 mm, reach margin below
1 cm, |alpha| within 2 deg of ALPHA_LIMIT, programmed joint jumps above 15 deg per
sample (IK branch flips), and a support-polygon margin of the final stance below
MARGIN (thigh-body pairs: clearance >= 0).  Random start (NINIT candidates) then a (1+4) local search, or with DE=1
differential evolution (population NP, ITERATIONS generations); 2 processes.

  tools/design/search-onto-top.py ALPHA_LIMIT_DEG SEED ITERATIONS [START.json]
environment: HEXCLIMB (default build/hexclimb), MARGIN (m, 0.08), NINIT (400),
  ONLY=stage,stage (penalise only those), VARY=key,key (mutate only those),
  MU (static bound target: each onto-top stage's largest mu* above it is penalised,
  an infinite one heavily; 0 = ignore the statics), MUW (weight of the largest mu* itself, 0.05),
  FIX=file.json (start values), OUT=front,rear (keep those feet outside the hip
  lines, y > 0.165 m), LEVER (m: standing pairs on the side at least this far apart
  while a pair swings in stages 3 and 4), TIE=1 (middle footholds at the final body x: a planar
  lateral crossing), EXTRA="key=value ..." (more --set, e.g. robot.thigh_radius=0.015)
Writes the best candidate to best_<alpha>_<seed>.json and prints its --set values.
"""
import subprocess, random, math, sys, json, re, os
from concurrent.futures import ThreadPoolExecutor
ROOT=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HEX=os.environ.get('HEXCLIMB',os.path.join(ROOT,'build','hexclimb')); SC=os.path.join(ROOT,'configs','scenarios','pole_climb.toml')
ALPHA_LIM=float(sys.argv[1]) if len(sys.argv)>1 else 80.2
SEED=int(sys.argv[2]) if len(sys.argv)>2 else 1
ITERS=int(sys.argv[3]) if len(sys.argv)>3 else 3000
import os
ONLY=os.environ.get('ONLY','').split(',') if os.environ.get('ONLY') else None
FIX=json.load(open(os.environ['FIX'])) if os.environ.get('FIX') else {}
VARY=os.environ.get('VARY','').split(',') if os.environ.get('VARY') else None
# name: (lo, hi)
P={'top_rise':(-0.3,0.3),'top_front_polar_deg':(-40,50),'rim_margin_m':(0.03,0.12),
   'top_middle_z':(-0.35,-0.02),'top_middle_polar_deg':(-50,50),'top_rear_z':(-0.45,-0.02),'top_rear_polar_deg':(-20,60),
   'top_turn_x':(-0.25,0.1),'top_turn_deg':(10,90),'top_body5_deg':(10,90),'top_turn_z':(0.08,0.4),'top_turn_split':(0,0.8),
   'fr_r':(0.1,0.215),'fr_t':(0,90),'m5_r':(0.05,0.215),'m5_t':(20,160),'re_r':(0.1,0.215),'re_t':(90,180),
   'mf_r':(0.05,0.215),'mf_t':(45,135),'top_body_x':(-0.05,0.05),'top_body5_x':(-0.2,0.1),'top_body5_z':(0.08,0.45),'top_body_z':(0.15,0.45),'top_step_height':(0.03,0.15),
   'x_star_top':(0.03,0.045),'top_body6_x':(-0.25,0.1),'top_body6_z':(0.0,0.45),'top_body6_deg':(30,90),
   'top_body45_x':(-0.3,0.1),'top_body45_z':(0.0,0.45),'top_body45_deg':(10,90),
   'top_roll_gap':(0.01,0.12),'top_roll_x':(-0.1,0.1)}
def sets(x):
    s={k:v for k,v in x.items() if not k[:3] in ('fr_','m5_','re_','mf_')}
    for pre,name in (('fr','front'),('m5','middle5'),('re','rear'),('mf','middle')):
        r,t=x[pre+'_r'],math.radians(x[pre+'_t'])
        s['top_%s_x'%name]=r*math.cos(t); s['top_%s_y'%name]=abs(r*math.sin(t))
    if os.environ.get('TIE'):
        s['top_middle_x']=s['top_body_x']
        s['top_middle5_x']=s['top_body_x']
    return s
def hull_margin(pts, c):
    # convex hull (monotone chain) then min signed distance from c to its edges (>0 inside)
    pts=sorted(set(pts))
    def cross(o,a,b): return (a[0]-o[0])*(b[1]-o[1])-(a[1]-o[1])*(b[0]-o[0])
    lo=[];up=[]
    for p in pts:
        while len(lo)>=2 and cross(lo[-2],lo[-1],p)<=0: lo.pop()
        lo.append(p)
    for p in reversed(pts):
        while len(up)>=2 and cross(up[-2],up[-1],p)<=0: up.pop()
        up.append(p)
    h=lo[:-1]+up[:-1]; m=1e9
    for i in range(len(h)):
        a,b=h[i],h[(i+1)%len(h)]; L=math.hypot(b[0]-a[0],b[1]-a[1])
        m=min(m,cross(a,b,c)/L)
    return m
MARGIN=float(os.environ.get('MARGIN','0.08'))
MU=float(os.environ.get('MU','0')); MUW=float(os.environ.get('MUW','0.05')) if MU>0 else 0.0
def stance_pen(s):
    pts=[]
    for n in ('front','middle','rear'):
        x,y=s['top_%s_x'%n],s['top_%s_y'%n]; pts+=[(x,y),(x,-y)]
    return 5*max(0,MARGIN-hull_margin(pts,(s['top_body_x'],0.0)))
OUT=os.environ.get('OUT','').split(',') if os.environ.get('OUT') else []
LEVER=float(os.environ.get('LEVER','0'))
def evaluate(x):
    s=sets(x)
    outpen=sum(10*max(0,0.165-s['top_%s_y'%n]) for n in OUT)
    # LEVER (m): the standing pairs on the side must stay this far apart while a pair swings
    # (front-middle in stage 3, middle-rear in stage 4): the couple m*g*d comes out of that lever.
    # (with pole.top_rear_first=true in EXTRA the middle pair moves in stage 3, front and rear standing)
    if LEVER>0:
        if 'pole.top_rear_first=true' not in os.environ.get('EXTRA',''):
            outpen+=10*max(0,LEVER-(-s['rim_margin_m']-s['top_middle_z']))
        outpen+=10*max(0,LEVER-(s['top_middle_z']-s['top_rear_z']))
    args=[HEX,'check',SC,'--set','pole.until="top"','--set','pole.start="pole"','--set','pole.start_height='+os.environ.get('START_HEIGHT','0.77')]
    for k,v in s.items(): args+=['--set','pole.%s=%.5f'%(k,v)]
    for e in os.environ.get('EXTRA','').split():
        args+=['--set',e]
    out=subprocess.run(args,capture_output=True,text=True)
    if out.returncode!=0 and 'stage' not in out.stdout: return 1e3, out.stderr.strip()[:200]
    pen=0.0; worst=[]; mumax=0.0
    for line in out.stdout.splitlines():
        m=re.match(r'(\S+)\s+(\d+)\s+(\d+)\s+(\d+)\s+([-\d.]+) m\s+([-\d.]+) deg\s+([-\d.]+) deg\s+(\S+)\s+([-\d.na]+) m',line)
        if not m: continue
        st=m.group(1)
        if not (st in ONLY if ONLY else (st.startswith('onto_top') or st=='hold')): continue
        unr,past=int(m.group(3)),int(m.group(4)); reach=float(m.group(5)); alpha=float(m.group(6)); jump=float(m.group(7))
        clr=float(m.group(9)) if m.group(9)!='nan' else 1
        mu=float(m.group(8)) if m.group(8) not in ('-','nan') else 0.0
        # A thigh hanging straight down from its hip touches the body box exactly at the end
        # of the hip housing (clearance 0 by construction): thigh-body pairs need no margin.
        need=0.0 if re.search(r'thigh - body', line) else 0.012
        p=10*max(0,need-clr)+0.05*unr+2*max(0,0.01-reach)+0.02*max(0,alpha-(ALPHA_LIM-2))+0.005*max(0,jump-15)
        if MU>0: p+=(4.0 if mu==float('inf') else 4*max(0,mu-MU)); mumax=max(mumax,min(mu,3.0))
        if p>0: worst.append((st,round(p,3)))
        pen+=p
    pen+=MUW*mumax
    if MU>0: worst.append(('mu*',round(mumax,3)))
    sp=stance_pen(s)
    if sp>0: worst.append(('stance',round(sp,3)))
    return pen+sp+outpen, worst
def rnd(rng):
    x={k:rng.uniform(*v) for k,v in P.items()}
    x.update({k:v for k,v in FIX.items() if not VARY or k not in VARY})
    return x
def mutate(x,rng,scale):
    y=dict(x)
    keys=VARY if VARY else list(P)
    for k in rng.sample(keys,min(len(keys),rng.randint(1,4))):
        lo,hi=P[k]; y[k]=min(hi,max(lo,y[k]+rng.gauss(0,scale*(hi-lo))))
    return y
rng=random.Random(SEED)
if os.environ.get('DE'):
    # Differential evolution (rand/1/bin, F in [0.4, 0.9], CR 0.3), population NP; the
    # best so far is written every 10 generations.
    from concurrent.futures import ThreadPoolExecutor
    pool=ThreadPoolExecutor(2); keys=VARY if VARY else list(P); NP=int(os.environ.get("NP","40"))
    popl=[rnd(rng) for _ in range(NP)]
    if len(sys.argv)>4: popl[0]=json.load(open(sys.argv[4]))
    fit=[r[0] for r in pool.map(evaluate,popl)]
    out='best_%s_%d.json'%(ALPHA_LIM,SEED)
    for g in range(ITERS):
        trials=[]
        for i in range(NP):
            a,b,c=rng.sample([j for j in range(NP) if j!=i],3)
            F=rng.uniform(0.4,0.9); jr=rng.randrange(len(keys)); t=dict(popl[i])
            for j,k in enumerate(keys):
                if rng.random()<0.3 or j==jr:
                    lo,hi=P[k]; v=popl[a][k]+F*(popl[b][k]-popl[c][k])
                    t[k]=v if lo<=v<=hi else rng.uniform(lo,hi)
            trials.append(t)
        for i,(p,w) in enumerate(pool.map(evaluate,trials)):
            if p<=fit[i]: popl[i],fit[i]=trials[i],p
        bi=min(range(NP),key=lambda i:fit[i])
        if g%10==0:
            print(g,round(fit[bi],4),evaluate(popl[bi])[1],flush=True)
            json.dump(popl[bi],open(out,'w'),indent=1)
        if MU==0 and fit[bi]==0: break
    json.dump(popl[bi],open(out,'w'),indent=1)
    print('final',fit[bi],evaluate(popl[bi])[1]); print(json.dumps(sets(popl[bi]),indent=1))
    sys.exit(0)
start=json.load(open(sys.argv[4])) if len(sys.argv)>4 else None
pool=ThreadPoolExecutor(2)
best=None
if start: best=(evaluate(start)[0],start)
else:
    cands=[rnd(rng) for _ in range(int(os.environ.get('NINIT','400')))]
    res=list(pool.map(evaluate,cands))
    best=min(zip([r[0] for r in res],cands),key=lambda t:t[0])
print('init',best[0],flush=True)
scale=0.1
for it in range(ITERS//4):
    cands=[mutate(best[1],rng,scale) for _ in range(4)]
    res=list(pool.map(evaluate,cands))
    for (p,w),c in zip(res,cands):
        if p<best[0]:
            best=(p,c); print(it,round(p,4),w,flush=True)
    if it%100==99: scale=max(0.02,scale*0.8)
    if best[0]==0: break
json.dump(best[1],open('best_%s_%d.json'%(ALPHA_LIM,SEED),'w'),indent=1)
print('final',best[0],evaluate(best[1])[1]); print(json.dumps(sets(best[1]),indent=1))
