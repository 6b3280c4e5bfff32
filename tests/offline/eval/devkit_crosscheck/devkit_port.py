#!/usr/bin/env python3
"""A literal port of the KITTI devkit's evaluation (evaluate_object.cpp: cleanData,
computeStatistics, getThresholds, eval_class) on axis-aligned boxes (yaw 0), kept apart from
the C++ evaluator so the two can be compared on random scenes (run.py).

usage: devkit_port.py SEED kitti|synthetic OUT_DIR
writes OUT_DIR/scene.txt (the scene, read by eval_devkit_crosscheck) and OUT_DIR/ref.json
(per "Class Metric level": [AP R40, AP R11, valid ground truth, thresholds], or null).
"kitti" applies the 2-D difficulty table and the detection min-height rule, "synthetic" the
given difficulty column and no min-height rule; both apply DontCare regions with the 2-D
criterion, as mixsup's EvalConfig::kitti() / synthetic() do.
"""
import json
import os
import random
import sys

random.seed(int(sys.argv[1]))
mode = sys.argv[2]
out_dir = sys.argv[3]
TYPES = ["Car","Pedestrian","Cyclist","Van","Person_sitting","Truck","DontCare"]
CLASSES = ["Car","Pedestrian","Cyclist"]
MIN_H=[40,25,25]; MAX_OCC=[0,1,2]; MAX_TR=[0.15,0.3,0.5]
TH={"Car":0.7,"Pedestrian":0.5,"Cyclist":0.5}
SIZE={"Car":(4,1.8,1.5),"Van":(5,2,2),"Truck":(8,2.5,3),"Pedestrian":(0.8,0.6,1.7),"Person_sitting":(0.8,0.6,1.2),"Cyclist":(1.8,0.6,1.7)}
def f32(x):
    import struct; return struct.unpack('f',struct.pack('f',x))[0]
frames=[]
for f in range(30):
    gts=[]; dets=[]
    for k in range(random.randint(0,14)):
        t=random.choice(TYPES[:6]+["Car","Car","Pedestrian","Cyclist"])
        if random.random()<0.08: t="DontCare"
        x=f32(random.uniform(0,60)); y=f32(random.uniform(-20,20)); z=f32(random.uniform(-1,0))
        l,w,h=SIZE.get(t,(1,1,1))
        l=f32(l*random.uniform(0.9,1.1)); w=f32(w*random.uniform(0.9,1.1)); h=f32(h)
        x1=f32(random.uniform(0,1100)); y1=f32(random.uniform(0,300)); hh=f32(random.uniform(10,90)); ww=f32(random.uniform(10,150))
        occ=random.randint(0,3); tr=f32(random.choice([0.0,0.1,0.2,0.4,0.6]))
        diff=random.randint(0,3)
        gts.append(dict(t=t,b=(x,y,z,l,w,h),bb=(x1,y1,f32(x1+ww),f32(y1+hh)),occ=occ,tr=tr,diff=diff))
        # detections near it
        if t!="DontCare":
            for r in range(random.choice([0,1,1,1,2])):
                dt=t if t in CLASSES else random.choice(CLASSES)
                if t=="Van" and random.random()<0.7: dt="Car"
                if t=="Person_sitting" and random.random()<0.7: dt="Pedestrian"
                jit=random.choice([0.0,0.1,0.3,0.6,1.0])
                b=(f32(x+random.uniform(-jit,jit)),f32(y+random.uniform(-jit,jit)),f32(z+random.uniform(-jit/3,jit/3)),l,w,h)
                dbb=(f32(x1+random.uniform(-5,5)),f32(y1+random.uniform(-5,5)),f32(x1+ww),f32(y1+hh*random.uniform(0.5,1.2)))
                dets.append(dict(t=dt,b=b,bb=dbb,s=f32(round(random.random(),3))))
    for k in range(random.randint(0,4)):  # false positives, some inside dontcare
        dt=random.choice(CLASSES); l,w,h=SIZE[dt]
        b=(f32(random.uniform(0,60)),f32(random.uniform(-20,20)),f32(-0.5),f32(l),f32(w),f32(h))
        dc=[g for g in gts if g["t"]=="DontCare"]
        if dc and random.random()<0.6:
            g=random.choice(dc); bb=(f32(g["bb"][0]+2),f32(g["bb"][1]+2),f32(g["bb"][2]-1),f32(g["bb"][3]-1))
        else:
            x1=f32(random.uniform(0,1100)); y1=f32(random.uniform(0,300)); bb=(x1,y1,f32(x1+50),f32(y1+random.uniform(10,80)))
        dets.append(dict(t=dt,b=b,bb=bb,s=f32(round(random.random(),3))))
    frames.append((gts,dets))

def inter1(a0,a1,b0,b1): return max(0.0,min(a1,b1)-max(a0,b0))
def iou(d,g,metric):
    dx,dy,dz,dl,dw,dh=d; gx,gy,gz,gl,gw,gh=g
    ix=inter1(dx-dl/2,dx+dl/2,gx-gl/2,gx+gl/2); iy=inter1(dy-dw/2,dy+dw/2,gy-gw/2,gy+gw/2)
    a=ix*iy
    if metric=="BEV": return a/(dl*dw+gl*gw-a)
    iz=inter1(dz-dh/2,dz+dh/2,gz-gh/2,gz+gh/2); v=a*iz
    return v/(dl*dw*dh+gl*gw*gh-v)
def img_ov(a,b):
    w=min(a[2],b[2])-max(a[0],b[0]); h=min(a[3],b[3])-max(a[1],b[1])
    if w<=0 or h<=0: return 0
    return w*h/((a[2]-a[0])*(a[3]-a[1]))
def kitti_level(g):
    hgt=g["bb"][3]-g["bb"][1]
    for L in range(3):
        if hgt>MIN_H[L] and g["occ"]<=MAX_OCC[L] and g["tr"]<=MAX_TR[L]: return L
    return 3
def clean(cls,gts,dets,L):
    ig=[];idt=[];n=0;dc=[]
    for g in gts:
        if g["t"]==cls: vc=1
        elif cls=="Pedestrian" and g["t"]=="Person_sitting": vc=0
        elif cls=="Car" and g["t"]=="Van": vc=0
        else: vc=-1
        lvl = kitti_level(g) if mode=="kitti" else g["diff"]
        ignore = lvl > L
        if vc==1 and not ignore: ig.append(0); n+=1
        elif vc==0 or (ignore and vc==1): ig.append(1)
        else: ig.append(-1)
    for g in gts:
        if g["t"]=="DontCare": dc.append(g)
    for d in dets:
        vc = 1 if d["t"]==cls else -1
        hgt=abs(d["bb"][3]-d["bb"][1])
        if mode=="kitti" and hgt<MIN_H[L]: idt.append(1)
        elif vc==1: idt.append(0)
        else: idt.append(-1)
    return ig,idt,n,dc
def stats(cls,gts,dets,dc,ig,idt,compute_fp,metric,thresh=0):
    NO=-1e7; tp=fp=fn=0; v=[]
    assigned=[False]*len(dets); ith=[False]*len(dets)
    if compute_fp:
        for i,d in enumerate(dets):
            if d["s"]<thresh: ith[i]=True
    for i,g in enumerate(gts):
        if ig[i]==-1: continue
        di=-1; valid=NO; maxo=0; ai=False
        for j,d in enumerate(dets):
            if idt[j]==-1 or assigned[j] or ith[j]: continue
            o=iou(d["b"],g["b"],metric)
            if not compute_fp and o>TH[cls] and d["s"]>valid: di=j; valid=d["s"]
            elif compute_fp and o>TH[cls] and (o>maxo or ai) and idt[j]==0: maxo=o; di=j; valid=1; ai=False
            elif compute_fp and o>TH[cls] and valid==NO and idt[j]==1: di=j; valid=1; ai=True
        if valid==NO and ig[i]==0: fn+=1
        elif valid!=NO and (ig[i]==1 or idt[di]==1): assigned[di]=True
        elif valid!=NO: tp+=1; v.append(dets[di]["s"]); assigned[di]=True
    if compute_fp:
        for i in range(len(dets)):
            if not (assigned[i] or idt[i]==-1 or idt[i]==1 or ith[i]): fp+=1
        ns=0
        for g in dc:
            for j,d in enumerate(dets):
                if assigned[j] or idt[j]==-1 or idt[j]==1 or ith[j]: continue
                if img_ov(d["bb"],g["bb"])>TH[cls]: assigned[j]=True; ns+=1
        fp-=ns
    return tp,fp,fn,v
def thresholds(v,n):
    v=sorted(v,reverse=True); cur=0; t=[]
    for i in range(len(v)):
        l=(i+1)/n; r=(i+2)/n if i<len(v)-1 else l
        if (r-cur)<(cur-l) and i<len(v)-1: continue
        t.append(v[i]); cur+=1/40.0
    return t
out={}
for cls in CLASSES:
    for metric in ["3D","BEV"]:
        for L in range(3):
            v=[]; n=0; per=[]
            for gts,dets in frames:
                ig,idt,nn,dc=clean(cls,gts,dets,L); n+=nn; per.append((ig,idt,dc))
                v+=stats(cls,gts,dets,dc,ig,idt,False,metric)[3]
            if n==0: out[f"{cls} {metric} {L}"]=None; continue
            t=thresholds(v,n)
            pr=[[0,0,0] for _ in t]
            for (gts,dets),(ig,idt,dc) in zip(frames,per):
                for k,th in enumerate(t):
                    a=stats(cls,gts,dets,dc,ig,idt,True,metric,th); pr[k][0]+=a[0]; pr[k][1]+=a[1]; pr[k][2]+=a[2]
            prec=[0.0]*41
            for k in range(len(t)): prec[k]=pr[k][0]/(pr[k][0]+pr[k][1]) if pr[k][0]+pr[k][1]>0 else 0.0
            for k in range(len(t)): prec[k]=max(prec[k:])
            out[f"{cls} {metric} {L}"]=(sum(prec[1:])/40*100, sum(prec[0::4])/11*100, n, len(t))
with open(os.path.join(out_dir, "scene.txt"), "w") as fh:
    for gts,dets in frames:
        fh.write("F\n")
        for g in gts: fh.write("G %s %r %r %r %r %r %r %d %d %r %r %r %r %r\n"%(g["t"],*g["b"],g["diff"],g["occ"],g["tr"],*g["bb"]))
        for d in dets: fh.write("D %s %r %r %r %r %r %r %r %r %r %r %r\n"%(d["t"],*d["b"],d["s"],*d["bb"]))
with open(os.path.join(out_dir, "ref.json"), "w") as fh:
    json.dump(out, fh, indent=0)
