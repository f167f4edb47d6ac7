<!-- A one-sided disk light over a diffuse floor, in Mitsuba 3's format: the twin of
     scenes/pbrt/disk-light.pbrt (the floor below the disk's centre has radiance
     a L r^2 / (h^2 + r^2) = 0.4; tests/renderer/test_disk.cpp).
     render scenes/mitsuba/disk-light.xml -o disk-light.exr -->
<scene version="3.0.0">
	<integrator type="path">
		<integer name="max_depth" value="5"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="30"/>
		<transform name="to_world">
			<lookat origin="3, 0, 0.3" target="0, 0, 0" up="0, 0, 1"/>
		</transform>
		<sampler type="independent">
			<integer name="sample_count" value="64"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="33"/>
			<integer name="height" value="33"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<!-- Floor at z = 0: the unit rectangle (normal +z) scaled. -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale value="20"/>
		</transform>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.5, 0.5, 0.5"/>
		</bsdf>
	</shape>

	<!-- The unit disk (normal +z) scaled to radius 0.5, raised to height 1, its normal turned down. -->
	<shape type="disk">
		<transform name="to_world">
			<scale value="0.5"/>
			<translate z="1"/>
		</transform>
		<boolean name="flip_normals" value="true"/>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0, 0, 0"/>
		</bsdf>
		<emitter type="area">
			<rgb name="radiance" value="4, 4, 4"/>
		</emitter>
	</shape>
</scene>
