// A perfect mirror sphere (radius 1) inside a direction-encoding sky: the sky's colour in
// direction d (POV-Ray's left-handed frame, y up) is rgb = 0.5 + 0.45·d, so each pixel of the
// render holds the direction its ray ends in and the crop error comes out in degrees.
// Same camera as mirror_ball.pov, beside this file (pinhole at <0,0,-DIST>).
// Render: povray +Idirection_ball.pov +Oout.exr +FE +W512 +H512 +AM2 +A0.0 +R4 -D
//         Declare=FOV=30 Declare=DIST=5 [Declare=LX=.. Declare=LY=.. to look beside the ball]
// Decode in the project's frame (right-handed, camera at +z): d = ((r−.5)/.45, (g−.5)/.45, −(b−.5)/.45).
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 8 }
#ifndef (FOV) #declare FOV = 30; #end
#ifndef (DIST) #declare DIST = 5; #end
#ifndef (LX) #declare LX = 0; #end
#ifndef (LY) #declare LY = 0; #end
camera {
  perspective
  location <0, 0, -DIST>
  look_at  <LX, LY, 0>
  right x*image_width/image_height
  angle FOV
}
sky_sphere {
  pigment {
    average
    pigment_map {
      [1 function { 0.5 + 0.45 * x } color_map { [0 rgb <0, 0, 0>] [1 rgb <3, 0, 0>] }]
      [1 function { 0.5 + 0.45 * y } color_map { [0 rgb <0, 0, 0>] [1 rgb <0, 3, 0>] }]
      [1 function { 0.5 + 0.45 * z } color_map { [0 rgb <0, 0, 0>] [1 rgb <0, 0, 3>] }]
    }
  }
}
sphere {
  <0, 0, 0>, 1
  pigment { rgb 0 }
  finish { emission 0 ambient 0 diffuse 0 specular 0 phong 0 reflection { 1 } }
}
