<!-- Image textures in Mitsuba 3's format: the twin of scenes/pbrt/textured-env.pbrt (a textured
     rectangle and a turned textured sphere with ../textures/tiles.png, and a checkerboard floor
     panel, under a constant white environment; their images agree within noise: tests/textures).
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

	<texture type="bitmap" id="tiles">
		<string name="filename" value="../textures/tiles.png"/>
		<string name="filter_type" value="nearest"/>
	</texture>

	<bsdf type="twosided" id="tiled">
		<bsdf type="diffuse">
			<ref name="reflectance" id="tiles"/>
		</bsdf>
	</bsdf>

	<shape type="rectangle">
		<transform name="to_world">
			<translate x="-1"/>
		</transform>
		<ref id="tiled"/>
	</shape>

	<shape type="sphere">
		<float name="radius" value="0.6"/>
		<transform name="to_world">
			<rotate x="1" angle="-60"/>
			<translate x="0.9" y="0.2" z="0.5"/>
		</transform>
		<ref id="tiled"/>
	</shape>

	<!-- The floor panel: the rectangle turned to face +y (its uv as Mitsuba's), then scaled and lowered. -->
	<shape type="rectangle">
		<transform name="to_world">
			<rotate x="1" angle="-90"/>
			<scale x="2" z="1"/>
			<translate y="-1.2"/>
		</transform>
		<bsdf type="twosided">
			<bsdf type="diffuse">
				<texture type="checkerboard" name="reflectance">
					<rgb name="color0" value="0.8, 0.7, 0.2"/>
					<rgb name="color1" value="0.1, 0.2, 0.6"/>
					<transform name="to_uv">
						<scale x="2" y="2"/>
					</transform>
				</texture>
			</bsdf>
		</bsdf>
	</shape>
</scene>
