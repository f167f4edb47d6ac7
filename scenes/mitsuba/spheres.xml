<!-- A Mitsuba 3 test scene of the reader's plugins; spheres.json is its twin in the renderer's
     JSON format (the same scene: their images agree within noise, tests/readers/test_mitsuba.cpp).
     render scenes/mitsuba/spheres.xml -D spp=64 -o spheres.exr -->
<scene version="3.0.0">
	<default name="spp" value="16"/>
	<default name="wall" value="0.3, 0.4, 0.6"/>
	<path value="."/>
	<include filename="materials.xml"/>

	<integrator type="path">
		<integer name="max_depth" value="6"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="40"/>
		<string name="fov_axis" value="x"/>
		<transform name="to_world">
			<lookat origin="0, 1, 6" target="0, 0, 0" up="0, 1, 0"/>
		</transform>
		<sampler type="independent">
			<integer name="sample_count" value="$spp"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="160"/>
			<integer name="height" value="120"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<!-- Floor: the unit rectangle turned to face +y, scaled, then lowered. -->
	<shape type="rectangle">
		<transform name="to_world">
			<rotate x="1" angle="-90"/>
			<scale value="2"/>
			<translate y="-1"/>
		</transform>
		<bsdf type="twosided">
			<bsdf type="diffuse">
				<rgb name="reflectance" value="0.6, 0.6, 0.55"/>
			</bsdf>
		</bsdf>
	</shape>

	<!-- Back wall: the unit rectangle (normal +z) scaled and moved back. -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="2" y="1.5"/>
			<translate value="0 0.5 -2"/>
		</transform>
		<ref id="wall"/>
	</shape>

	<shape type="cube">
		<transform name="to_world">
			<scale value="0.5"/>
			<translate x="1.2" y="-0.5" z="0.2"/>
		</transform>
		<bsdf type="roughconductor">
			<string name="distribution" value="ggx"/>
			<float name="alpha" value="0.2"/>
			<rgb name="specular_reflectance" value="0.9, 0.7, 0.4"/>
		</bsdf>
	</shape>

	<shape type="sphere">
		<point name="center" x="-1" y="-0.4" z="0.5"/>
		<float name="radius" value="0.6"/>
		<bsdf type="dielectric">
			<string name="int_ior" value="bk7"/>
			<string name="ext_ior" value="air"/>
		</bsdf>
	</shape>

	<shape type="sphere">
		<transform name="to_world">
			<scale value="0.5"/>
			<translate x="0.2" y="-0.5" z="-0.8"/>
		</transform>
		<bsdf type="conductor">
			<spectrum name="specular_reflectance" value="0.8"/>
		</bsdf>
	</shape>

	<!-- A small spherical area light. -->
	<shape type="sphere">
		<point name="center" value="0.5, 1.6, 0.8"/>
		<float name="radius" value="0.15"/>
		<emitter type="area">
			<rgb name="radiance" value="20, 18, 15"/>
		</emitter>
	</shape>

	<emitter type="point">
		<point name="position" x="-2" y="3" z="2"/>
		<rgb name="intensity" value="6"/>
	</emitter>

	<emitter type="constant">
		<rgb name="radiance" value="0.1"/>
	</emitter>
</scene>
