// The curves comparison scene for POV-Ray 3.7 (written by benches/curves_scene.py; raio's
// twin is scenes/curves.toml). Rendered by benches/peers.sh curves with
//   povray +Ibenches/curves.pov +W640 +H360 +AM1 +A0.0 +R2 -J +WT2 File_Gamma=sRGB
// POV-Ray term -> raio term (the same numbers in both files; as in benches/glass_scene.py):
//   sphere_sweep { b_spline n, <p1>, r1, ... <pn>, rn tolerance 1e-6 }
//                                                      -> [[curve]] basis = "bspline", kind = "round",
//                                                         points = [p1 ... pn], radii = [r1 ... rn]
//   finish ambient a, diffuse d, pigment c, phong p, phong_size s
//                                                      -> k_a = a*c, k_d = d*c, k_s = p, n = s
//   max_trace_level N+1, adc_bailout 1e-3              -> max_depth = N
//   +AM1 +A0.0 +R2 -J                                  -> spp = 5, pattern = "center-grid"
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 11 adc_bailout 0.001 ambient_light rgb 1 }
background { rgb <0.35, 0.45, 0.6> }
camera { perspective
  location <0, 3.2, 7.5>
  up y  right -x*image_width/image_height  sky y
  angle 65.810435   // horizontal; = vertical 40 deg at 640:360
  look_at <0, 0.9, 0>
}
light_source { <-4, 7, 5> color rgb <1, 1, 1> }
plane { y, 0
  clipped_by { box { <-10, -1, -12>, <10, 1, 14> } }
  texture { pigment { checker rgb <0.85, 0.85, 0.8>, rgb <0.12, 0.16, 0.3> translate <0, -0.5, 0> }
    finish { ambient 0.1 diffuse 0.7 } }
}
sphere_sweep { b_spline 7,
  <-2.6, -0.3, 0.6>, 0.32,
  <-2.4, 0, 0.6>, 0.3,
  <-2, 1.6, 0.3>, 0.22,
  <-1, 2.2, 0>, 0.12,
  <0, 1.2, -0.3>, 0.2,
  <0.8, 0, -0.2>, 0.28,
  <1, -0.3, -0.2>, 0.3
  tolerance 1e-6
  texture { pigment { rgb <0.85, 0.35, 0.2> } finish { ambient 0.1 diffuse 0.7 phong 0.5 phong_size 30 } }
}
sphere_sweep { b_spline 11,
  <2.3, 0.15, 0.4>, 0.18,
  <2.03513, 0.35, 0.948329>, 0.166,
  <1.44096, 0.55, 1.08169>, 0.152,
  <0.96715, 0.75, 0.699166>, 0.138,
  <0.972269, 0.95, 0.0902357>, 0.124,
  <1.45244, 1.15, -0.284271>, 0.11,
  <2.04429, 1.35, -0.140935>, 0.096,
  <2.2999, 1.55, 0.41177>, 0.082,
  <2.02585, 1.75, 0.955568>, 0.068,
  <1.42952, 1.95, 1.07892>, 0.054,
  <0.962209, 2.15, 0.688483>, 0.04
  tolerance 1e-6
  texture { pigment { rgb <0.25, 0.55, 0.85> } finish { ambient 0.1 diffuse 0.7 phong 0.5 phong_size 30 } }
}
sphere_sweep { b_spline 8,
  <-1.4, 0.16, 1.9>, 0.1,
  <-0.95, 0.239333, 2.23725>, 0.130372,
  <-0.5, 0.139557, 2.08043>, 0.154728,
  <-0.05, 0.0859348, 1.65928>, 0.168245,
  <0.4, 0.199529, 1.59079>, 0.168245,
  <0.85, 0.223879, 1.97529>, 0.154728,
  <1.3, 0.10401, 2.24949>, 0.130372,
  <1.75, 0.110549, 2.01168>, 0.1
  tolerance 1e-6
  texture { pigment { rgb <0.3, 0.75, 0.3> } finish { ambient 0.1 diffuse 0.7 phong 0.5 phong_size 30 } }
}
