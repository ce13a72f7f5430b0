// The CSG comparison scene for POV-Ray 3.7 (written by benches/csg_scene.py; raio's twin
// is scenes/csg.toml). Rendered by benches/peers.sh csg with
//   povray +Ibenches/csg.pov +W640 +H360 +AM1 +A0.0 +R2 -J +WT2 File_Gamma=sRGB
// POV-Ray term -> raio term (the same numbers in both files; as in benches/glass_scene.py):
//   union / merge / intersection / difference { A B }  -> [[csg]] operation, [[csg.operand]]s
//   texture on the CSG, texture on an operand          -> the csg's material, the operand's own
//   box { min, max }, sphere, cylinder, cone, torus    -> box, sphere, cylinder, cone, torus
//   finish ambient a, diffuse d, pigment c, phong p, phong_size s
//                                                      -> k_a = a*c, k_d = d*c, k_s = p, n = s
//   pigment rgbf <r,g,b,1>, interior ior n, reflection { 0, 1 fresnel on }, conserve_energy
//                                                      -> transmission = [r,g,b], ior = n
//   max_trace_level N+1, adc_bailout 1e-3              -> max_depth = N
//   +AM1 +A0.0 +R2 -J                                  -> spp = 5, pattern = "center-grid"
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 11 adc_bailout 0.001 ambient_light rgb 1 }
background { rgb <0.35, 0.45, 0.6> }
camera { perspective
  location <0, 2.6, 7.5>
  up y  right -x*image_width/image_height  sky y
  angle 65.810435   // horizontal; = vertical 40 deg at 640:360
  look_at <0, 0.8, 0>
}
light_source { <-4, 7, 5> color rgb <1, 1, 1> }
plane { y, 0
  clipped_by { box { <-10, -1, -12>, <10, 1, 14> } }
  texture { pigment { checker rgb <0.85, 0.85, 0.8>, rgb <0.12, 0.16, 0.3> translate <0, -0.5, 0> }
    finish { ambient 0.1 diffuse 0.7 } }
}
difference {
  sphere { <-1.5, 0.85, 0.5>, 0.85 }
  box { <-1.5, 0.85, 0.5>, <-0.4, 2, 1.6> }
  texture { pigment { rgbf <0.85, 0.95, 1, 1> } finish { ambient 0 diffuse 0 phong 0.8 phong_size 200 reflection { 0, 1 fresnel on } conserve_energy } } interior { ior 1.5 }
}
intersection {
  sphere { <1.35, 0.8, 0.9>, 0.9 }
  sphere { <1.35, 0.8, 0.1>, 0.9 }
  texture { pigment { rgbf <0.85, 0.95, 1, 1> } finish { ambient 0 diffuse 0 phong 0.8 phong_size 200 reflection { 0, 1 fresnel on } conserve_energy } } interior { ior 1.5 }
}
merge {
  difference {
    box { <-0.55, 0, -1.7>, <0.55, 1.1, -0.6> }
    cylinder { <0, 0.55, -2>, <0, 0.55, -0.3>, 0.35 }
  }
  sphere { <0, 1.1, -1.15>, 0.4 texture { pigment { rgb <0.9, 0.2, 0.2> } finish { ambient 0.1 diffuse 0.7 phong 0.6 phong_size 40 } } }
  texture { pigment { rgb <0.85, 0.45, 0.25> } finish { ambient 0.1 diffuse 0.7 phong 0.6 phong_size 40 } }
}
union {
  torus { 0.6, 0.2 translate <2.4, 0.25, -1.6> }
  cone { <2.4, 0, -1.6>, 0.45, <2.4, 1.4, -1.6>, 0 texture { pigment { rgb <0.2, 0.6, 0.6> } finish { ambient 0.1 diffuse 0.7 phong 0.6 phong_size 40 } } }
  texture { pigment { rgb <0.95, 0.75, 0.2> } finish { ambient 0.1 diffuse 0.7 phong 0.6 phong_size 40 } }
}
