# Mean-centring decision for docs/import.md: at equal storage (K+1 images),
# uncentred PCA with K+1 components against centred PCA with K components plus
# the mean image, on a synthetic sun-up day (12 spatial patterns on smooth
# daylight curves, noise growing with the sun). Run: /usr/bin/python3 bench/centring_measurement.py
import numpy as np
rng=np.random.default_rng(1)
N=64*48*3; T=170  # sun-up frames of a day at 5-minute steps
t=np.linspace(0,1,T)
elev=np.sin(np.pi*t)
# indirect = sum of spatial patterns times smooth day curves (sun patches moving: many components)
P=rng.random((N,12)).astype(np.float32)
curves=np.stack([elev**(1+0.3*j)*np.cos(np.pi*j*t*0.5) for j in range(12)],1)
X=(P@curves.T).astype(np.float64)
X+=0.01*rng.standard_normal(X.shape)*elev
def err_uncentred(K):
    U,s,Vt=np.linalg.svd(X,full_matrices=False); R=(U[:,:K]*s[:K])@Vt[:K]; return np.linalg.norm(X-R)/np.linalg.norm(X)
def err_centred(K):
    m=X.mean(1,keepdims=True); Xc=X-m; U,s,Vt=np.linalg.svd(Xc,full_matrices=False); R=m+(U[:,:K]*s[:K])@Vt[:K]; return np.linalg.norm(X-R)/np.linalg.norm(X)
for K in (1,2,3,5,10):
    print(f"images stored {K+1}: uncentred K={K+1} rel.err {err_uncentred(K+1):.5f}   centred K={K}+mean rel.err {err_centred(K):.5f}")
