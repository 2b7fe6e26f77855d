import time, numpy as np
import pinsusp
from pinsusp import native
from pinsusp.study.coords import apply_offsets, model_document
from pinsusp.study.tolerance import StudySpec, prepare
from pinsusp.study.evaluate import KCSettings
from pinsusp.model.variant import variant_from_document
spec = StudySpec(model="macpherson", tolerances=[("all", "±0.5mm")], samples=50, settings=KCSettings(steps=51))
ev, coords, _, x = prepare(spec)
doc, where = model_document("macpherson")
b = ev.builder()
vs = [variant_from_document(b, apply_offsets(doc, coords, x[i])) for i in range(50)]
print(vs[0].model.nq, vs[0].model.nv, vs[0].n_constraints)
for f,name in [(lambda s: native._linkage(s),'linkage'),(lambda s: native.kernel(s, damper=False),'kernel')]:
    t=time.perf_counter()
    for s in vs: f(s)
    print(name, (time.perf_counter()-t)/50*1e3,'ms')
