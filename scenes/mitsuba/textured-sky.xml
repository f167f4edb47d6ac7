<!-- Image textures in Mitsuba 3's format: the twin of scenes/pbrt/textured-sky.pbrt (the textured
     objects of textured-objects.xml under ../env-sky/soft-sky-latlong.exr, the same sky as the pbrt-v4
     file's equal-area map in Mitsuba's latitude-longitude mapping; their images agree within noise:
     tests/textures).
     render scenes/mitsuba/textured-sky.xml -D spp=64 -o textured-sky.exr -->
<scene version="3.0.0">
	<default name="spp" value="16"/>
	<integrator type="path">
		<integer name="max_depth" value="5"/>
	</integrator>
	<sensor type="perspective">
		<float name="fov" value="40"/>
		<transform name="to_world">
			<lookat origin="0, 0.3, 5" target="0, 0, 0" up="0, 1, 0"/>
		</transform>
		<sampler type="independent">
			<integer name="sample_count" value="$spp"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="64"/>
			<integer name="height" value="64"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<emitter type="envmap">
		<string name="filename" value="../env-sky/soft-sky-latlong.exr"/>
	</emitter>

	<!-- A grey backdrop behind the objects, 8 x 8 at z = -1.5, filling the view: the camera sees the
	     sky only through the objects' shading (seen directly, pbrt-v4 looks the map up by nearest
	     texel and Mitsuba bilinearly, a difference of the formats, not of the light). -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale value="4"/>
			<translate z="-1.5"/>
		</transform>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.5, 0.5, 0.5"/>
		</bsdf>
	</shape>

	<include filename="textured-objects.xml"/>
</scene>
