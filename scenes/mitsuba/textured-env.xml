<!-- Image textures in Mitsuba 3's format: the twin of scenes/pbrt/textured-env.pbrt (the textured
     objects of textured-objects.xml under a constant white environment; their images agree within
     noise: tests/textures).
     render scenes/mitsuba/textured-env.xml -D spp=64 -o textured-env.exr -->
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

	<emitter type="constant">
		<rgb name="radiance" value="1, 1, 1"/>
	</emitter>

	<include filename="textured-objects.xml"/>
</scene>
