// The glass comparison scene for POV-Ray 3.7 (written by benches/glass_scene.py;
// raio's twin is scenes/glass_peers.toml). Rendered by benches/peers.sh with
//   povray +Ibenches/glass.pov +W640 +H360 +AM1 +A0.0 +R2 -J +WT2 File_Gamma=sRGB
// POV-Ray term -> raio term (the same numbers in both files):
//   global_settings ambient_light 1     -> [render] ambient = 1
//   finish ambient a, pigment c         -> k_a = a*c (material ambient)
//   finish diffuse d, pigment c         -> k_d = d*c (material diffuse)
//   finish phong p, phong_size s        -> k_s = p (white), n = s (specular, shininess)
//   finish reflection { r }             -> k_r = r (reflectivity), angle-independent
//   no fade_distance/fade_power         -> [render] attenuation = "none"
//   checker c0, c1 (unit cubes)         -> floor squares of two materials (two meshes)
//   pigment rgbf <r,g,b,1>, interior ior n, reflection { 0, 1 fresnel on }, conserve_energy
//                                       -> transmission = [r,g,b], ior = n: exact unpolarised
//                                          Fresnel R, R*reflected + (1-R)*colour*refracted
//                                          at every surface, total internal reflection
//   difference { sphere R, sphere r }   -> sphere R of glass + sphere r of air (ior 1,
//                                          transmission 1, the glass's phong): nested media
//   shadow through filter pigment       -> filtered shadow (product of transmission colours)
//   area_light a1, a2, n1, n2 (no jitter, no adaptive, area_illumination on)
//                                       -> [[light]] type = "rect", axis1, axis2, grid = [n1, n2]
//                                          (n1, n2 powers of two: only then does POV-Ray's
//                                          recursive 4-corner averaging weigh every point alike)
//   max_trace_level N+1, adc_bailout 1e-3 -> max_depth = N, contribution cut-off 1e-3
//   +AM1 +A0.0 +R2 -J                   -> spp = 5, pattern = "center-grid"
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 11 adc_bailout 0.001 ambient_light rgb 1 }
background { rgb <0.35, 0.45, 0.6> }
camera { perspective
  location <0, 2.2, 7.5>
  up y  right -x*image_width/image_height  sky y
  angle 65.810435   // horizontal; = vertical 40 deg at 640:360
  look_at <0, 0.7, 0>
}
light_source { <-3, 6, 4> color rgb <1, 1, 1>
  area_light <2, 0, 0>, <0, 0, 2>, 4, 4  area_illumination on
}
plane { y, 0
  clipped_by { box { <-10, -1, -12>, <10, 1, 14> } }
  texture { pigment { checker rgb <0.85, 0.85, 0.8>, rgb <0.12, 0.16, 0.3> translate <0, -0.5, 0> }
    finish { ambient 0.1 diffuse 0.7 } }
}
mesh { triangle { <-4, 0, -3.5>, <4, 0, -3.5>, <4, 3, -3.5> } triangle { <-4, 0, -3.5>, <4, 3, -3.5>, <-4, 3, -3.5> }
  texture { pigment { rgb 1 } finish { ambient 0 diffuse 0 reflection { 0.9 } } }
}
sphere { <-1.25, 0.8, 0.6>, 0.8
  texture { pigment { rgbf <0.75, 0.9, 1, 1> } finish { ambient 0 diffuse 0 phong 0.8 phong_size 200 reflection { 0, 1 fresnel on } conserve_energy } }
  interior { ior 1.5 }
}
difference {
  sphere { <1.25, 0.8, 0.9>, 0.8 }
  sphere { <1.25, 0.8, 0.9>, 0.68 }
  texture { pigment { rgbf <1, 1, 1, 1> } finish { ambient 0 diffuse 0 phong 0.8 phong_size 200 reflection { 0, 1 fresnel on } conserve_energy } }
  interior { ior 1.5 }
}
sphere { <-0.4, 0.5, -1.6>, 0.5 texture { pigment { rgb <0.9, 0.25, 0.2> } finish { ambient 0.1 diffuse 0.7 phong 0.6 phong_size 40 } } }
sphere { <1.6, 0.6, -1.9>, 0.6 texture { pigment { rgb <0.25, 0.7, 0.3> } finish { ambient 0.1 diffuse 0.7 phong 0.6 phong_size 40 } } }
sphere { <-2.6, 0.45, -1.2>, 0.45 texture { pigment { rgb <0.95, 0.75, 0.2> } finish { ambient 0.1 diffuse 0.7 phong 0.6 phong_size 40 } } }
