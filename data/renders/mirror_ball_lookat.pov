// mirror_ball.pov (beside this file) with look_at <LX, LY, 0> (camera beside the ball) and the
// camera turned YAW degrees about the ball (+y). venice_offaxis_fov50.jpg: env.hdr =
// polyhaven_venice.hdr, FOV=50 DIST=6 LX=1.0 LY=-0.6; venice_view{0,90}_fov30.jpg: FOV=30 DIST=5
// YAW=0 / 90 / 150; venice_yaw60_elev30_fov30.jpg: FOV=30 DIST=5 YAW=60 ELEV=30 (the camera ELEV degrees
// above the ball's equator, still looking at it). Then: oiiotool out.exr --ch R,G,B --colorconvert
// linear sRGB --compression jpeg:92 (95 for the views).
// Perfect mirror sphere (analytic, radius 1) inside a latlong HDR environment.
// Environment: a latlong Radiance file named env.hdr in the working directory
// (POV-Ray's I/O restrictions only allow files in/below the current directory).
// Render:  povray +Ipovray_mirror_ball.pov +Oout.exr +FE +W512 +H512 +AM2 +A0.0 +R4 -D
// Optional: Declare=FOV=30 Declare=DIST=5 (horizontal FOV in degrees, camera distance)
// POV-Ray is left-handed, y up: camera at <0,0,-DIST> looking +z; this is the same
// physical layout as the Blender script (Blender x = pov x, Blender y = pov z, Blender z = pov y).
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 8 }
#ifndef (FOV) #declare FOV = 30; #end
#ifndef (DIST) #declare DIST = 5; #end
#ifndef (LX) #declare LX = 0; #end
#ifndef (YAW) #declare YAW = 0; #end
#ifndef (LY) #declare LY = 0; #end
#ifndef (ELEV) #declare ELEV = 0; #end
camera {
  perspective
  location <DIST * cos(radians(ELEV)) * sin(radians(YAW)), DIST * sin(radians(ELEV)), -DIST * cos(radians(ELEV)) * cos(radians(YAW))>
  look_at  <LX, LY, 0>
  right x*image_width/image_height
  angle FOV                     // horizontal field of view, degrees
}
sky_sphere {
  pigment {
    image_map { hdr "env.hdr" gamma 1.0 map_type 1 interpolate 2 }
    scale <-1, 1, 1>   // mirror x: makes the lookup match blender_mirror_ball.py /
                       // ref_mirror_ball.py (image centre = +x, pov +z at u=0.25, top row = +y)
  }
}
sphere {
  <0, 0, 0>, 1
  pigment { rgb 0 }
  finish { emission 0 ambient 0 diffuse 0 specular 0 phong 0 reflection { 1 } }
}
