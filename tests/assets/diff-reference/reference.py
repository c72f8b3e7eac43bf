"""Computes reference.json: every pair of pairs.py measured by the tools people check image
metrics against. Run once (CI does not need Python):

    python3 -m venv /tmp/refenv && /tmp/refenv/bin/pip install scikit-image vtk flip-evaluator
    /tmp/refenv/bin/python tests/assets/diff-reference/reference.py

- ssim: skimage.metrics.structural_similarity(channel_axis=2, data_range=255,
  gaussian_weights=True, sigma=1.5, use_sample_covariance=False);
- vtk_ssim: VTK's vtkImageSSIM with SetInputToLab on the images scaled by 1/255 and put through
  vtkImageRGBToXYZ and vtkImageXYZToLAB, then vtkImageSSIM.ComputeErrorMetrics (tight, loose);
- flip: flip_evaluator.evaluate(..., "LDR") at its default 67 ppd, the mean;
- abs: RMSE, PSNR, max and the fraction of pixels with a channel more than 5 levels off, in
  f64 on the 8-bit values (ashlar's defaults: 5/255 tolerance).
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import pairs  # noqa: E402

import flip_evaluator  # noqa: E402
import skimage  # noqa: E402
import vtk  # noqa: E402
from skimage.metrics import structural_similarity  # noqa: E402
from vtk.util import numpy_support  # noqa: E402


def vtk_image(img):
    data = vtk.vtkImageData()
    h, w, _ = img.shape
    data.SetDimensions(w, h, 1)
    arr = numpy_support.numpy_to_vtk(img.reshape(-1, 3).astype(np.float64) / 255.0, deep=True)
    data.GetPointData().SetScalars(arr)
    xyz = vtk.vtkImageRGBToXYZ()
    xyz.SetInputData(data)
    lab = vtk.vtkImageXYZToLAB()
    lab.SetInputConnection(xyz.GetOutputPort())
    lab.Update()
    out = vtk.vtkImageData()
    out.DeepCopy(lab.GetOutput())
    return out


def vtk_ssim(a, b):
    f = vtk.vtkImageSSIM()
    f.SetInputData(vtk_image(a))
    f.SetImageData(vtk_image(b))
    f.SetInputToLab()
    f.Update()
    scalars = f.GetOutput().GetPointData().GetScalars()
    tight, loose = vtk.reference(0.0), vtk.reference(0.0)
    vtk.vtkImageSSIM.ComputeErrorMetrics(scalars, tight, loose)
    return float(tight), float(loose)


def abs_figures(a, b):
    d = np.abs(a.astype(np.float64) - b.astype(np.float64))
    rmse = float(np.sqrt(np.mean(d * d)) / 255.0)
    return {
        "max": float(d.max() / 255.0),
        "rmse": rmse,
        "psnr": None if rmse == 0 else float(20.0 * np.log10(1.0 / rmse)),
        "failing_fraction": float(np.mean(d.max(axis=2) > 5)),
    }


def main():
    out = {"versions": {"scikit-image": skimage.__version__, "vtk": vtk.vtkVersion.GetVTKVersion(), "flip-evaluator": "1.7", "numpy": np.__version__}, "pairs": {}}
    for name, (a, b) in pairs.pairs().items():
        ssim = structural_similarity(a, b, channel_axis=2, data_range=255, gaussian_weights=True, sigma=1.5, use_sample_covariance=False)
        tight, loose = vtk_ssim(a, b)
        flip_map, flip_mean, _ = flip_evaluator.evaluate(a.astype(np.float32) / 255.0, b.astype(np.float32) / 255.0, "LDR")
        out["pairs"][name] = {
            "size": [pairs.W, pairs.H],
            "fnv1a": [pairs.fnv1a(a), pairs.fnv1a(b)],
            "ssim": float(ssim),
            "vtk_ssim": {"tight": tight, "loose": loose},
            "flip_mean": float(flip_mean),
            "abs": abs_figures(a, b),
        }
        print(name, out["pairs"][name])
    path = os.path.join(os.path.dirname(__file__), "reference.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
